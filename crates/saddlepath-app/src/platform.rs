//! What differs between the browser and the desktop: downloads, file picking, the URL, the
//! clipboard, and checking that a save reached storage.

use std::cell::RefCell;
use std::rc::Rc;

use crate::error::{AppError, AppResult};

/// A file read asynchronously (the browser's file picker), waiting for the app's next frame.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct IncomingFile {
    /// The file's name.
    pub name: String,
    /// Its text, or why it could not be read.
    pub text: Result<String, String>,
}

/// Files waiting to be imported.
pub type Inbox = Rc<RefCell<Vec<IncomingFile>>>;

/// Offers `bytes` as a download named `name` (browser) or writes it to the working directory
/// (desktop). Returns a message saying where it went.
///
/// # Errors
/// [`AppError::Io`] when the browser or the file system refuses.
pub fn download(name: &str, mime: &str, bytes: &[u8]) -> AppResult<String> {
    #[cfg(target_arch = "wasm32")]
    {
        web::download(name, mime, bytes)
            .map_err(|e| AppError::Io(format!("download failed: {e}")))?;
        Ok(format!("Downloaded {name}"))
    }
    #[cfg(not(target_arch = "wasm32"))]
    {
        let _ = mime; // The desktop names the type by the file's extension.
        std::fs::write(name, bytes)
            .map_err(|e| AppError::Io(format!("cannot write {name}: {e}")))?;
        let path = std::env::current_dir()
            .map_or_else(|_| name.to_owned(), |d| d.join(name).display().to_string());
        Ok(format!("Saved {path}"))
    }
}

/// The full link for a URL fragment: the page's address with `#fragment` (browser), or just
/// `#fragment` (desktop, to paste after the site's address).
#[must_use]
pub fn share_url(fragment: &str) -> String {
    #[cfg(target_arch = "wasm32")]
    {
        web::page_address().map_or_else(|| format!("#{fragment}"), |a| format!("{a}#{fragment}"))
    }
    #[cfg(not(target_arch = "wasm32"))]
    {
        format!("#{fragment}")
    }
}

/// Copies `text` to the clipboard (through egui, and the browser's async clipboard on the web).
pub fn copy_text(ctx: &egui::Context, text: &str) {
    ctx.copy_text(text.to_owned());
    #[cfg(target_arch = "wasm32")]
    web::copy_text(text);
}

/// The page's URL fragment (`#…`), if any (browser only).
#[must_use]
pub fn url_fragment() -> Option<String> {
    #[cfg(target_arch = "wasm32")]
    {
        web::hash()
    }
    #[cfg(not(target_arch = "wasm32"))]
    {
        None
    }
}

/// Removes the fragment from the address bar, so a reload restores the saved document rather
/// than the link's (browser only).
pub fn clear_url_fragment() {
    #[cfg(target_arch = "wasm32")]
    web::clear_hash();
}

/// Whether the device has a touch screen (the browser's `navigator.maxTouchPoints`; never on
/// the desktop build), so the app is sized for fingers from its first frame.
#[must_use]
pub fn has_touch_screen() -> bool {
    #[cfg(target_arch = "wasm32")]
    {
        web_sys::window().is_some_and(|w| w.navigator().max_touch_points() > 0)
    }
    #[cfg(not(target_arch = "wasm32"))]
    {
        false
    }
}

/// True where [`pick_file`] works (the browser).
#[must_use]
pub fn can_pick_files() -> bool {
    cfg!(target_arch = "wasm32")
}

/// Opens the browser's file picker; the chosen file's text arrives in `inbox`.
///
/// # Errors
/// [`AppError::Io`] on the desktop (use paste or drag-and-drop there) or if the page refuses.
pub fn pick_file(inbox: &Inbox, ctx: &egui::Context) -> AppResult<()> {
    #[cfg(target_arch = "wasm32")]
    {
        web::pick_file(inbox.clone(), ctx.clone())
            .map_err(|e| AppError::Io(format!("cannot open the file picker: {e}")))
    }
    #[cfg(not(target_arch = "wasm32"))]
    {
        let _ = (inbox, ctx);
        Err(AppError::Io(
            "drop a .json file on the window or paste its text".into(),
        ))
    }
}

/// Reads a file dropped on the window into `inbox` (at once natively, asynchronously on the web),
/// refusing files over the 2 MB limit.
pub fn read_dropped(file: &egui::DroppedFileHandle, inbox: &Inbox, ctx: &egui::Context) {
    let name = file.path().file_name().map_or_else(
        || "the dropped file".to_owned(),
        |n| n.to_string_lossy().into_owned(),
    );
    let to_text = |bytes: Vec<u8>| -> Result<String, String> {
        if bytes.len() > crate::document::MAX_DOCUMENT_BYTES {
            Err(format!(
                "the file is {} KB, the limit is 2048 KB",
                bytes.len() / 1024
            ))
        } else {
            String::from_utf8(bytes).map_err(|_| "not a text file".to_owned())
        }
    };
    #[cfg(not(target_arch = "wasm32"))]
    {
        let too_big = std::fs::metadata(file.path())
            .is_ok_and(|m| m.len() > crate::document::MAX_DOCUMENT_BYTES as u64);
        let text = if too_big {
            Err("the file is larger than 2048 KB".to_owned())
        } else {
            file.bytes().and_then(to_text)
        };
        inbox.borrow_mut().push(IncomingFile { name, text });
        ctx.request_repaint();
    }
    #[cfg(target_arch = "wasm32")]
    {
        let (file, inbox, ctx) = (file.clone(), inbox.clone(), ctx.clone());
        wasm_bindgen_futures::spawn_local(async move {
            let text = file.bytes_async().await.and_then(to_text);
            inbox.borrow_mut().push(IncomingFile { name, text });
            ctx.request_repaint();
        });
    }
}

/// Checks that storage now holds `value` under `key` (the browser's localStorage can refuse
/// silently, e.g. when full or in private mode). Always fine on the desktop.
///
/// # Errors
/// [`AppError::Io`] when the value did not arrive.
pub fn verify_saved(key: &str, value: &str) -> AppResult<()> {
    #[cfg(target_arch = "wasm32")]
    {
        if web::local_storage_get(key).as_deref() == Some(value) {
            Ok(())
        } else {
            Err(AppError::Io(
                "the browser did not save the document (storage full or disabled?)".into(),
            ))
        }
    }
    #[cfg(not(target_arch = "wasm32"))]
    {
        let _ = (key, value);
        Ok(())
    }
}

#[cfg(target_arch = "wasm32")]
mod web {
    use wasm_bindgen::JsCast as _;
    use wasm_bindgen::prelude::*;

    use super::{Inbox, IncomingFile};

    fn js_error(e: &JsValue) -> String {
        e.as_string().unwrap_or_else(|| format!("{e:?}"))
    }

    pub fn download(name: &str, mime: &str, bytes: &[u8]) -> Result<(), String> {
        let window = web_sys::window().ok_or("no window")?;
        let document = window.document().ok_or("no document")?;
        let array = js_sys::Array::new();
        array.push(&js_sys::Uint8Array::from(bytes));
        let options = web_sys::BlobPropertyBag::new();
        options.set_type(mime);
        let blob = web_sys::Blob::new_with_u8_array_sequence_and_options(&array, &options)
            .map_err(|e| js_error(&e))?;
        let url = web_sys::Url::create_object_url_with_blob(&blob).map_err(|e| js_error(&e))?;
        let anchor: web_sys::HtmlAnchorElement = document
            .create_element("a")
            .map_err(|e| js_error(&e))?
            .dyn_into()
            .map_err(|_| "not an anchor")?;
        anchor.set_href(&url);
        anchor.set_download(name);
        anchor.click();
        web_sys::Url::revoke_object_url(&url).ok();
        Ok(())
    }

    pub fn page_address() -> Option<String> {
        let location = web_sys::window()?.location();
        let href = location.href().ok()?;
        Some(href.split('#').next().unwrap_or_default().to_owned())
    }

    pub fn copy_text(text: &str) {
        if let Some(window) = web_sys::window() {
            // The promise's outcome is not awaited: egui's own copy is the fallback.
            drop(window.navigator().clipboard().write_text(text));
        }
    }

    pub fn hash() -> Option<String> {
        let hash = web_sys::window()?.location().hash().ok()?;
        (!hash.is_empty()).then_some(hash)
    }

    pub fn clear_hash() {
        let Some(window) = web_sys::window() else {
            return;
        };
        let Some(address) = page_address() else {
            return;
        };
        if let Ok(history) = window.history() {
            history
                .replace_state_with_url(&JsValue::NULL, "", Some(&address))
                .ok();
        }
    }

    pub fn local_storage_get(key: &str) -> Option<String> {
        web_sys::window()?
            .local_storage()
            .ok()??
            .get_item(key)
            .ok()?
    }

    pub fn pick_file(inbox: Inbox, ctx: egui::Context) -> Result<(), String> {
        let document = web_sys::window()
            .and_then(|w| w.document())
            .ok_or("no document")?;
        let input: web_sys::HtmlInputElement = document
            .create_element("input")
            .map_err(|e| js_error(&e))?
            .dyn_into()
            .map_err(|_| "not an input")?;
        input.set_type("file");
        input.set_accept(".json,application/json,.csv,text/csv");
        let target = input.clone();
        let on_change = Closure::once_into_js(move || {
            let Some(file) = target.files().and_then(|f| f.get(0)) else {
                return;
            };
            let name = file.name();
            let size = file.size();
            if size > crate::document::MAX_DOCUMENT_BYTES as f64 {
                inbox.borrow_mut().push(IncomingFile {
                    name,
                    text: Err(format!(
                        "the file is {:.0} KB, the limit is 2048 KB",
                        size / 1024.0
                    )),
                });
                ctx.request_repaint();
                return;
            }
            let promise = file.text();
            wasm_bindgen_futures::spawn_local(async move {
                let text = wasm_bindgen_futures::JsFuture::from(promise)
                    .await
                    .map_err(|e| js_error(&e))
                    .and_then(|v| v.as_string().ok_or_else(|| "not text".to_owned()));
                inbox.borrow_mut().push(IncomingFile { name, text });
                ctx.request_repaint();
            });
        });
        input.set_onchange(Some(on_change.unchecked_ref()));
        input.click();
        Ok(())
    }
}
