//! A small static file server on `127.0.0.1` for `dist/`: GET and HEAD, correct MIME types
//! (including `application/wasm`), no caching, one thread per connection.

use std::fs;
use std::io::{BufRead, BufReader, Write};
use std::net::{SocketAddr, TcpListener, TcpStream};
use std::path::{Component, Path, PathBuf};
use std::thread;

use crate::Result;

/// Binds `127.0.0.1:port` (port 0 picks a free one) and serves `dir` on a background thread.
/// Returns the bound address; the server lives as long as the process.
pub fn spawn(dir: &Path, port: u16) -> Result<SocketAddr> {
    let (listener, addr) = bind(port)?;
    let dir = dir.to_path_buf();
    thread::spawn(move || accept_loop(&listener, &dir));
    Ok(addr)
}

/// Serves `dir` on `127.0.0.1:port` until the process is stopped.
pub fn serve_forever(dir: &Path, port: u16) -> Result {
    let (listener, addr) = bind(port)?;
    println!(
        "\nServing {} at http://{addr}/  (Ctrl+C to stop)",
        dir.display()
    );
    accept_loop(&listener, dir);
    Ok(())
}

fn bind(port: u16) -> Result<(TcpListener, SocketAddr)> {
    let listener = TcpListener::bind(("127.0.0.1", port)).map_err(|error| {
        format!("cannot listen on 127.0.0.1:{port}: {error} (try `--port <another>`)")
    })?;
    let addr = listener.local_addr().map_err(|error| error.to_string())?;
    Ok((listener, addr))
}

fn accept_loop(listener: &TcpListener, dir: &Path) {
    for stream in listener.incoming().flatten() {
        let dir = dir.to_path_buf();
        thread::spawn(move || {
            // A client that hangs up early is its own business; the server keeps going.
            if let Err(error) = respond(stream, &dir) {
                eprintln!("serve: {error}");
            }
        });
    }
}

/// Reads one request from `stream` and answers it, then closes the connection.
fn respond(stream: TcpStream, dir: &Path) -> std::io::Result<()> {
    let mut reader = BufReader::new(stream.try_clone()?);
    let mut request_line = String::new();
    reader.read_line(&mut request_line)?;
    // Skip the headers: nothing in them changes the answer.
    let mut header = String::new();
    while reader.read_line(&mut header)? > 2 {
        header.clear();
    }
    let mut parts = request_line.split_whitespace();
    let (method, target) = (
        parts.next().unwrap_or_default(),
        parts.next().unwrap_or_default(),
    );
    let mut stream = stream;
    if method != "GET" && method != "HEAD" {
        return send(
            &mut stream,
            "405 Method Not Allowed",
            "text/plain; charset=utf-8",
            b"method not allowed\n",
            true,
        );
    }
    let body_wanted = method == "GET";
    let Some(mut path) = resolve(dir, target) else {
        return send(
            &mut stream,
            "400 Bad Request",
            "text/plain; charset=utf-8",
            b"bad path\n",
            body_wanted,
        );
    };
    if path.is_dir() {
        path.push("index.html");
    }
    match fs::read(&path) {
        Ok(body) => send(&mut stream, "200 OK", mime_type(&path), &body, body_wanted),
        Err(_) => send(
            &mut stream,
            "404 Not Found",
            "text/plain; charset=utf-8",
            b"not found\n",
            body_wanted,
        ),
    }
}

fn send(
    stream: &mut TcpStream,
    status: &str,
    content_type: &str,
    body: &[u8],
    with_body: bool,
) -> std::io::Result<()> {
    let head = format!(
        "HTTP/1.1 {status}\r\nContent-Type: {content_type}\r\nContent-Length: {}\r\n\
         Cache-Control: no-cache\r\nX-Content-Type-Options: nosniff\r\nConnection: close\r\n\r\n",
        body.len()
    );
    stream.write_all(head.as_bytes())?;
    if with_body {
        stream.write_all(body)?;
    }
    stream.flush()
}

/// Maps a request target (`/web/styles.css?v=1`) to a file under `dir`, refusing anything that would
/// leave it (`..`, absolute or Windows-style parts).
fn resolve(dir: &Path, target: &str) -> Option<PathBuf> {
    let path = target.split(['?', '#']).next()?;
    let decoded = percent_decode(path)?;
    let mut resolved = dir.to_path_buf();
    for part in decoded.split('/') {
        if part.is_empty() || part == "." {
            continue;
        }
        let mut components = Path::new(part).components();
        match (components.next(), components.next()) {
            (Some(Component::Normal(name)), None) if !part.contains('\\') => resolved.push(name),
            _ => return None,
        }
    }
    Some(resolved)
}

/// Decodes `%XX` escapes; `None` for malformed escapes or non-UTF-8 results.
fn percent_decode(text: &str) -> Option<String> {
    let bytes = text.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = std::str::from_utf8(bytes.get(i + 1..i + 3)?).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

/// The Content-Type for a file, by extension.
fn mime_type(path: &Path) -> &'static str {
    match path
        .extension()
        .and_then(|ext| ext.to_str())
        .map(str::to_ascii_lowercase)
        .as_deref()
    {
        Some("html" | "htm") => "text/html; charset=utf-8",
        Some("js" | "mjs") => "text/javascript; charset=utf-8",
        Some("wasm") => "application/wasm",
        Some("css") => "text/css; charset=utf-8",
        Some("json") => "application/json",
        Some("webmanifest") => "application/manifest+json",
        Some("svg") => "image/svg+xml",
        Some("png") => "image/png",
        Some("ico") => "image/x-icon",
        Some("txt") => "text/plain; charset=utf-8",
        _ => "application/octet-stream",
    }
}

#[cfg(test)]
mod tests {
    use super::{mime_type, percent_decode, resolve, spawn};
    use std::io::{Read, Write};
    use std::net::TcpStream;
    use std::path::Path;

    #[test]
    fn resolves_inside_the_root_only() {
        let root = Path::new("site");
        assert_eq!(resolve(root, "/"), Some(root.to_path_buf()));
        assert_eq!(
            resolve(root, "/web/styles.css?v=2"),
            Some(root.join("web").join("styles.css"))
        );
        assert_eq!(resolve(root, "/a%20b.txt"), Some(root.join("a b.txt")));
        assert_eq!(resolve(root, "/../secret"), None);
        assert_eq!(resolve(root, "/web/%2e%2e/%2e%2e/secret"), None);
        assert_eq!(resolve(root, "/..%5csecret"), None);
        assert_eq!(percent_decode("%zz"), None);
    }

    #[test]
    fn names_the_types_browsers_insist_on() {
        assert_eq!(
            mime_type(Path::new("saddlepath_app_bg.wasm")),
            "application/wasm"
        );
        assert_eq!(
            mime_type(Path::new("saddlepath_app.js")),
            "text/javascript; charset=utf-8"
        );
        assert_eq!(
            mime_type(Path::new("index.html")),
            "text/html; charset=utf-8"
        );
        assert_eq!(mime_type(Path::new("icon.SVG")), "image/svg+xml");
    }

    fn get(addr: std::net::SocketAddr, target: &str) -> String {
        let mut stream = TcpStream::connect(addr).expect("connect to the test server");
        write!(stream, "GET {target} HTTP/1.1\r\nHost: x\r\n\r\n").expect("send request");
        let mut response = String::new();
        stream.read_to_string(&mut response).expect("read response");
        response
    }

    #[test]
    fn serves_files_over_http() {
        let dir = std::env::temp_dir().join(format!("xtask-serve-test-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("web")).expect("create test dir");
        std::fs::write(dir.join("index.html"), "<p>hello</p>").expect("write index");
        std::fs::write(dir.join("web").join("app.wasm"), b"\0asm").expect("write wasm");
        let addr = spawn(&dir, 0).expect("bind a free port");

        let index = get(addr, "/");
        assert!(index.starts_with("HTTP/1.1 200 OK"), "index: {index}");
        assert!(index.ends_with("<p>hello</p>"), "index body: {index}");
        let wasm = get(addr, "/web/app.wasm");
        assert!(
            wasm.contains("Content-Type: application/wasm"),
            "wasm: {wasm}"
        );
        assert!(
            get(addr, "/nope.js").starts_with("HTTP/1.1 404"),
            "missing file must be 404"
        );
        assert!(
            get(addr, "/../index.html").starts_with("HTTP/1.1 400"),
            "escape must be refused"
        );
        std::fs::remove_dir_all(&dir).expect("remove test dir");
    }
}
