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
    playback_through_the_hook(&handle).await;
}

fn state(handle: &saddlepath_app::web::WebHandle) -> serde_json::Value {
    serde_json::from_str(&handle.state()).expect("state is JSON")
}

fn number(v: &serde_json::Value, what: &str) -> f64 {
    v.as_f64()
        .unwrap_or_else(|| panic!("{what} is not a number: {v}"))
}

/// Resolves after `ms` milliseconds (the app's frames run meanwhile).
async fn sleep_ms(ms: i32) {
    let promise = js_sys::Promise::new(&mut |resolve, _| {
        web_sys::window()
            .expect("window")
            .set_timeout_with_callback_and_timeout_and_arguments_0(&resolve, ms)
            .expect("setTimeout");
    });
    wasm_bindgen_futures::JsFuture::from(promise)
        .await
        .expect("timer");
}

/// `play`, `pause`, `seek` and the fields they drive; none of them is an edit.
async fn playback_through_the_hook(handle: &saddlepath_app::web::WebHandle) {
    let s = state(handle);
    assert_eq!(s["playing"], false, "paused at the start");
    assert_eq!(number(&s["time"], "time"), 0.0, "at t = 0");
    let revision = s["revision"].clone();
    handle.seek(5.0).expect("seek");
    let s = state(handle);
    assert_eq!(number(&s["time"], "time"), 5.0, "seek(5)");
    assert!(
        s["active_saddle"].as_u64().is_some_and(|i| i >= 3),
        "at 5 s the heart is past saddle 4: {}",
        s["active_saddle"]
    );
    let smp = &s["position"]["smp"];
    assert!(
        smp[0].is_number() && smp[1].is_number(),
        "the SMP end effector: {smp}"
    );
    handle.play().expect("play");
    // A slow (debug) frame advances at most 0.1 s, and on a loaded machine frames may be far
    // apart: the time runs, if slower than the clock, within a few seconds.
    let mut s = state(handle);
    for _ in 0..50 {
        sleep_ms(200).await;
        s = state(handle);
        if number(&s["time"], "time") > 5.0 {
            break;
        }
    }
    assert_eq!(s["playing"], true, "playing");
    let t = number(&s["time"], "time");
    assert!(t > 5.0, "time runs: {t}");
    // Frames ran (the time moved), so there is a median CPU time, and a frame that lays out the
    // whole app takes a measurable time (above the browser timer's 0.1 ms grain), yet far
    // under 2 s even in a debug build on a loaded machine.
    let frame_ms = number(&s["frame_ms"], "frame_ms after frames ran");
    assert!(
        frame_ms.is_finite() && frame_ms > 0.0 && frame_ms < 2000.0,
        "frame_ms {frame_ms}"
    );
    handle.pause().expect("pause");
    let paused = number(&state(handle)["time"], "time");
    sleep_ms(200).await;
    assert_eq!(
        number(&state(handle)["time"], "time"),
        paused,
        "paused time stands still"
    );
    handle.seek(-3.0).expect("seek");
    assert_eq!(number(&state(handle)["time"], "time"), 0.0, "clamped to 0");
    handle.seek(1e9).expect("seek");
    assert_eq!(
        number(&state(handle)["time"], "time"),
        10.0,
        "clamped to the end"
    );
    assert_eq!(
        state(handle)["revision"],
        revision,
        "playback is not an edit"
    );
    let s = state(handle);
    let predicted = s["dwell"]["predicted"].as_array().map(Vec::len);
    assert_eq!(predicted, Some(10), "a predicted dwell per saddle");
    assert_eq!(s["held"], serde_json::Value::Null, "nothing held");
    handle.seek(3.0).expect("seek");
    handle.hold().expect("hold");
    let s = state(handle);
    assert_eq!(s["held"], s["active_saddle"], "holds the active saddle");
    handle.release().expect("release");
    assert_eq!(state(handle)["held"], serde_json::Value::Null, "released");
    let before = number(&state(handle)["dwell"]["measured"][3], "measured dwell");
    handle.set_dwell(3, before + 0.5).expect("a longer dwell");
    let after = number(&state(handle)["dwell"]["measured"][3], "measured dwell");
    assert!(
        (after - (before + 0.5)).abs() < 0.05 * (before + 0.5),
        "saddle 4 dwells {after} s, asked {}",
        before + 0.5
    );
    assert!(handle.set_dwell(99, 1.0).is_err(), "no saddle 100");
    assert!(handle.set_dwell(2, -1.0).is_err(), "a negative dwell");
    // K = 1000: too many saddles to fill 10 s at dt = 0.01, so the paper's timing, not a refusal.
    handle.set_kernels(1000).expect("K = 1000");
    assert_eq!(state(handle)["kernels"], 1000, "K = 1000");
    assert!(handle.set_kernels(1001).is_err(), "K = 1001 refused");
    handle.set_kernels(100).expect("K = 100");
    assert_eq!(state(handle)["kernels"], 100, "K = 100");
    let before = state(handle)["dmp"]["weights"].clone();
    handle.set_param("alpha_x", 0.7).expect("α_x");
    assert_ne!(
        state(handle)["dmp"]["weights"],
        before,
        "the DMP re-learned"
    );
    assert!(handle.set_param("alpha_x", -1.0).is_err(), "a negative α_x");
    assert!(handle.set_param("gamma", 1.0).is_err(), "an unknown name");
    assert!(
        state(handle)["goal_screen"]["x"].is_number(),
        "the goal is on screen"
    );
    assert!(handle.set_topology("cycle").is_ok(), "cycle");
    assert!(
        handle.set_topology("tree").is_err(),
        "unknown topology refused"
    );
    assert!(handle.show_tab("Eq. 9").is_ok(), "the Fig. 7 tab");
    assert!(handle.show_tab("Nope").is_err(), "unknown tab refused");
}
