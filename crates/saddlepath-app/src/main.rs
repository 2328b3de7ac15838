//! The native entry: `cargo run -p saddlepath-app`.

#[cfg(not(target_arch = "wasm32"))]
fn main() -> eframe::Result {
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("Saddlepath: DMP vs SMP")
            .with_inner_size([1280.0, 800.0])
            .with_min_inner_size([800.0, 500.0]),
        ..Default::default()
    };
    eframe::run_native(
        "saddlepath",
        options,
        Box::new(|cc| Ok(Box::new(saddlepath_app::SaddlepathApp::new(cc)))),
    )
}

#[cfg(target_arch = "wasm32")]
fn main() {
    // The browser entry is `WebHandle` in the library (built with `--lib`).
}
