//! Starts the real app with eframe on a canvas in the browser and reads the test hook.
//! Its own test binary: eframe installs a panic hook, which must not meet another test's panic.

#![cfg(target_arch = "wasm32")]

use wasm_bindgen::JsCast as _;
use wasm_bindgen_test::{wasm_bindgen_test, wasm_bindgen_test_configure};

wasm_bindgen_test_configure!(run_in_browser);

#[wasm_bindgen_test]
async fn the_app_starts_and_reports_its_state() {
    let document = web_sys::window()
        .and_then(|w| w.document())
        .expect("document");
    let canvas: web_sys::HtmlCanvasElement = document
        .create_element("canvas")
        .expect("canvas")
        .dyn_into()
        .expect("a canvas element");
    canvas.set_id("saddlepath_canvas");
    canvas
        .set_attribute("style", "width: 1000px; height: 700px")
        .expect("style");
    document
        .body()
        .expect("body")
        .append_child(&canvas)
        .expect("attach");
    let handle = saddlepath_app::web::WebHandle::new();
    handle.start(canvas).await.expect("starts");
    let state: serde_json::Value = serde_json::from_str(&handle.state()).expect("state is JSON");
    assert_eq!(state["kernels"], 10, "K = 10");
    assert!(state["smp"]["cost"]["total"].is_number(), "SMP cost");
    assert_eq!(
        state["smp"]["weights"].as_array().map(Vec::len),
        Some(2),
        "2 × K weights"
    );
    handle.load_preset("heart").expect("heart");
    assert!(
        handle.load_preset("square").is_err(),
        "unknown preset refused"
    );
    let state: serde_json::Value = serde_json::from_str(&handle.state()).expect("state is JSON");
    assert!(
        state["revision"].as_u64().is_some_and(|r| r >= 1),
        "revision counts the preset"
    );
}
