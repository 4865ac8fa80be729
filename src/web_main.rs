//! The explainer in a web page: the wasm32 entry point that `web/build.sh` builds and
//! wasm-bindgen starts when the page loads (see `shadelab::app::web`).

#[cfg(target_arch = "wasm32")]
fn main() {
    shadelab::app::web::start();
}

#[cfg(not(target_arch = "wasm32"))]
fn main() {
    eprintln!("shadelab-web runs in a browser: build the page with `sh web/build.sh`");
    std::process::exit(1);
}
