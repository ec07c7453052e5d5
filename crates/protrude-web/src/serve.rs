//! The tiny static server of `protrude web --serve`: files of one folder over HTTP/1.1
//! on 127.0.0.1, one thread per connection, nothing cached, nothing outside the folder.
//!
//! It also takes `POST /report`: the page in test mode (`&test=1&report=1`) posts its
//! result there (pixels, packed uniforms, or the error it showed), and the test that
//! started the server reads it with [`Server::next_report`].

use crate::error::WebError;
use std::io::{BufRead, BufReader, Read, Write};
use std::net::{TcpListener, TcpStream};
use std::path::{Component, Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{channel, Receiver, Sender};
use std::sync::Arc;
use std::time::Duration;

/// The largest report body accepted (a 4096x4096 frame's pixels as JSON fit).
const MAX_BODY: usize = 512 << 20;

/// A running server; it stops when dropped.
pub struct Server {
    port: u16,
    stop: Arc<AtomicBool>,
    reports: Receiver<Vec<u8>>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl Server {
    /// Serves `root` on 127.0.0.1:`port` (0: any free port). A port in use is
    /// [`WebError::PortInUse`].
    pub fn start(root: &Path, port: u16) -> Result<Self, WebError> {
        if !root.join("index.html").is_file() {
            return Err(WebError::NotASite(root.to_owned()));
        }
        let listener = TcpListener::bind(("127.0.0.1", port)).map_err(|e| match e.kind() {
            std::io::ErrorKind::AddrInUse => WebError::PortInUse(port),
            _ => WebError::Io { doing: "listening on", path: PathBuf::from(format!("127.0.0.1:{port}")), source: e },
        })?;
        let port = listener.local_addr().map(|a| a.port()).unwrap_or(port);
        let stop = Arc::new(AtomicBool::new(false));
        let (tx, reports) = channel();
        let root = root.to_owned();
        let stopping = stop.clone();
        let thread = std::thread::spawn(move || {
            for stream in listener.incoming() {
                if stopping.load(Ordering::SeqCst) {
                    break;
                }
                let Ok(stream) = stream else { continue };
                let (root, tx) = (root.clone(), tx.clone());
                std::thread::spawn(move || {
                    // A broken connection concerns only its own request.
                    let _ = handle(stream, &root, &tx);
                });
            }
        });
        Ok(Server { port, stop, reports, thread: Some(thread) })
    }

    /// The port it listens on.
    pub fn port(&self) -> u16 {
        self.port
    }

    /// The page's address.
    pub fn url(&self) -> String {
        format!("http://127.0.0.1:{}/", self.port)
    }

    /// The next body posted to `/report`, waiting at most `timeout`.
    pub fn next_report(&self, timeout: Duration) -> Option<Vec<u8>> {
        self.reports.recv_timeout(timeout).ok()
    }

    /// Serves until the process ends.
    pub fn wait(mut self) {
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
        // Wake the accept loop so it sees the flag.
        let _ = TcpStream::connect(("127.0.0.1", self.port));
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

fn handle(stream: TcpStream, root: &Path, reports: &Sender<Vec<u8>>) -> std::io::Result<()> {
    stream.set_read_timeout(Some(Duration::from_secs(30)))?;
    let mut reader = BufReader::new(stream.try_clone()?);
    let mut stream = stream;
    let mut line = String::new();
    reader.read_line(&mut line)?;
    let mut parts = line.split_whitespace();
    let (method, target) = (parts.next().unwrap_or(""), parts.next().unwrap_or("/"));
    let mut length = 0usize;
    loop {
        let mut header = String::new();
        if reader.read_line(&mut header)? == 0 || header.trim().is_empty() {
            break;
        }
        if let Some((k, v)) = header.split_once(':') {
            if k.trim().eq_ignore_ascii_case("content-length") {
                length = v.trim().parse().unwrap_or(0);
            }
        }
    }
    let path = target.split(['?', '#']).next().unwrap_or("/");
    match method {
        "POST" if path == "/report" && length <= MAX_BODY => {
            let mut body = vec![0; length];
            reader.read_exact(&mut body)?;
            let _ = reports.send(body);
            respond(&mut stream, "204 No Content", "text/plain", b"")
        }
        "GET" | "HEAD" => match file_of(root, path).and_then(|p| std::fs::read(&p).ok().map(|b| (p, b))) {
            Some((p, body)) => {
                let body = if method == "HEAD" { Vec::new() } else { body };
                respond(&mut stream, "200 OK", content_type(&p), &body)
            }
            None => respond(&mut stream, "404 Not Found", "text/plain", b"not found\n"),
        },
        _ => respond(&mut stream, "405 Method Not Allowed", "text/plain", b"method not allowed\n"),
    }
}

/// The file under `root` a request path names, if it stays inside `root`.
fn file_of(root: &Path, path: &str) -> Option<PathBuf> {
    let rel = path.trim_start_matches('/');
    let rel = if rel.is_empty() { "index.html" } else { rel };
    let rel = Path::new(rel);
    if !rel.components().all(|c| matches!(c, Component::Normal(_))) {
        return None;
    }
    let p = root.join(rel);
    p.is_file().then_some(p)
}

fn content_type(p: &Path) -> &'static str {
    match p.extension().and_then(|e| e.to_str()).unwrap_or("") {
        "html" => "text/html; charset=utf-8",
        "js" => "text/javascript; charset=utf-8",
        "json" => "application/json",
        "wgsl" => "text/plain; charset=utf-8",
        "png" => "image/png",
        _ => "application/octet-stream",
    }
}

fn respond(stream: &mut TcpStream, status: &str, ty: &str, body: &[u8]) -> std::io::Result<()> {
    let head = format!(
        "HTTP/1.1 {status}\r\nContent-Type: {ty}\r\nContent-Length: {}\r\nCache-Control: no-store\r\nConnection: close\r\n\r\n",
        body.len()
    );
    stream.write_all(head.as_bytes())?;
    stream.write_all(body)?;
    stream.flush()
}

#[cfg(test)]
mod tests {
    use super::file_of;
    use std::path::Path;

    #[test]
    fn paths_outside_the_folder_are_never_served() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("web");
        assert!(file_of(&root, "/").is_some());
        assert!(file_of(&root, "/app.js").is_some());
        assert!(file_of(&root, "/../Cargo.toml").is_none());
        assert!(file_of(&root, "//etc/passwd").is_none());
        assert!(file_of(&root, "/nothing.js").is_none());
    }
}
