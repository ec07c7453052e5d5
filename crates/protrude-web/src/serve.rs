//! The tiny static server of `protrude web --serve`: files of one folder over HTTP/1.1
//! on 127.0.0.1, one thread per connection, nothing cached, nothing outside the folder.
//!
//! It answers **range requests**, as a tileset in the page needs (a PMTiles archive is
//! read a directory and a tile at a time): every file is sent with `Accept-Ranges:
//! bytes`; `Range: bytes=A-B`, `bytes=A-` and `bytes=-N` (one range) give `206 Partial
//! Content` with its `Content-Range`, the end clamped to the file; a range that starts
//! past the end is `416 Range Not Satisfiable` with `Content-Range: bytes */LEN`. As
//! RFC 9110 asks, a `Range` it cannot parse, or one of several ranges, is ignored and
//! the whole file sent (200). Files are streamed from disk, never read whole, so an
//! archive of any size is served in constant memory. Responses allow any origin to read
//! them (a page elsewhere may stream an archive served here).
//!
//! [`Link`] makes it serve as over a slow connection (a bandwidth shared by every request,
//! and a latency before each answer), to see how a page behaves on one
//! (`protrude web --serve --link-mbps N`).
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

/// A slow connection to serve over: every response's bytes share one bandwidth, and
/// each waits `latency` before its first byte.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Link {
    /// Bytes a second, shared by every connection.
    pub bytes_per_second: f64,
    /// Time before each response starts.
    pub latency: Duration,
}

impl Link {
    /// A link of `mbps` megabits a second with `latency_ms` milliseconds of latency.
    pub fn new(mbps: f64, latency_ms: f64) -> Result<Link, WebError> {
        let usable = mbps > 0.0 && mbps.is_finite() && latency_ms >= 0.0 && latency_ms.is_finite();
        if !usable {
            return Err(WebError::Link(format!(
                "{mbps} Mbit/s with {latency_ms} ms latency: expected a bandwidth above 0 and a latency of 0 or more"
            )));
        }
        Ok(Link { bytes_per_second: mbps * 1e6 / 8.0, latency: Duration::from_secs_f64(latency_ms / 1e3) })
    }
}

/// The time the shared link is busy until (a queue of chunks in send order).
#[derive(Debug)]
struct Wire {
    link: Link,
    busy_until: std::sync::Mutex<std::time::Instant>,
}

impl Wire {
    /// Waits until `bytes` more have crossed the link.
    fn send(&self, bytes: usize) {
        let now = std::time::Instant::now();
        let done = {
            let mut busy = self.busy_until.lock().unwrap_or_else(|p| p.into_inner());
            let start = (*busy).max(now);
            *busy = start + Duration::from_secs_f64(bytes as f64 / self.link.bytes_per_second);
            *busy
        };
        std::thread::sleep(done.saturating_duration_since(now));
    }
}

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
        Self::start_with(root, port, None)
    }

    /// [`Server::start`], serving as over `link` where one is given.
    pub fn start_with(root: &Path, port: u16, link: Option<Link>) -> Result<Self, WebError> {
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
        let wire =
            link.map(|link| Arc::new(Wire { link, busy_until: std::sync::Mutex::new(std::time::Instant::now()) }));
        let thread = std::thread::spawn(move || {
            for stream in listener.incoming() {
                if stopping.load(Ordering::SeqCst) {
                    break;
                }
                let Ok(stream) = stream else { continue };
                let (root, tx, wire) = (root.clone(), tx.clone(), wire.clone());
                std::thread::spawn(move || {
                    // A broken connection concerns only its own request.
                    let _ = handle(stream, &root, &tx, wire.as_deref());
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

/// One HTTP/1.1 request's line and the headers this server reads.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Request {
    /// `GET`, `HEAD`, `POST`, ...
    pub method: String,
    /// The path, without its query or fragment.
    pub path: String,
    /// `Content-Length` (0 when absent).
    pub content_length: usize,
    /// `Range`, as sent.
    pub range: Option<String>,
}

/// Reads a request's line and headers from `reader` (its body, if any, follows).
pub fn read_request(reader: &mut impl BufRead) -> std::io::Result<Request> {
    let mut line = String::new();
    reader.read_line(&mut line)?;
    let mut parts = line.split_whitespace();
    let (method, target) = (parts.next().unwrap_or(""), parts.next().unwrap_or("/"));
    let (mut content_length, mut range) = (0usize, None);
    loop {
        let mut header = String::new();
        if reader.read_line(&mut header)? == 0 || header.trim().is_empty() {
            break;
        }
        if let Some((k, v)) = header.split_once(':') {
            if k.trim().eq_ignore_ascii_case("content-length") {
                content_length = v.trim().parse().unwrap_or(0);
            } else if k.trim().eq_ignore_ascii_case("range") {
                range = Some(v.trim().to_owned());
            }
        }
    }
    let path = target.split(['?', '#']).next().unwrap_or("/").to_owned();
    Ok(Request { method: method.to_owned(), path, content_length, range })
}

fn handle(stream: TcpStream, root: &Path, reports: &Sender<Vec<u8>>, wire: Option<&Wire>) -> std::io::Result<()> {
    stream.set_read_timeout(Some(Duration::from_secs(30)))?;
    let mut reader = BufReader::new(stream.try_clone()?);
    let mut stream = stream;
    let Request { method, path, content_length: length, range } = read_request(&mut reader)?;
    let (method, path) = (method.as_str(), path.as_str());
    match method {
        "POST" if path == "/report" && length <= MAX_BODY => {
            let mut body = vec![0; length];
            reader.read_exact(&mut body)?;
            let _ = reports.send(body);
            respond(&mut stream, "204 No Content", "text/plain", b"")
        }
        "GET" | "HEAD" => match file_of(root, path) {
            Some(p) => {
                if let Some(w) = wire {
                    std::thread::sleep(w.link.latency);
                }
                send_file(&mut stream, &p, range.as_deref(), method == "HEAD", wire)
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

/// What a `Range` header asks of a file of `len` bytes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum RangeAsk {
    /// No range, or one to ignore (unparseable, several ranges): the whole file.
    Whole,
    /// Bytes `start..=end`, inside the file.
    Part(u64, u64),
    /// A range that starts past the end (or a suffix of zero bytes).
    Unsatisfiable,
}

/// Reads a `Range` header (see the module docs).
fn range_of(header: Option<&str>, len: u64) -> RangeAsk {
    let Some(spec) = header.and_then(|h| h.strip_prefix("bytes=")) else { return RangeAsk::Whole };
    if spec.contains(',') {
        return RangeAsk::Whole;
    }
    let Some((a, b)) = spec.trim().split_once('-') else { return RangeAsk::Whole };
    let number = |s: &str| -> Option<u64> {
        (!s.is_empty() && s.bytes().all(|c| c.is_ascii_digit())).then(|| s.parse().ok()).flatten()
    };
    match (a.trim(), b.trim()) {
        ("", suffix) => match number(suffix) {
            Some(0) => RangeAsk::Unsatisfiable,
            Some(_) if len == 0 => RangeAsk::Unsatisfiable,
            Some(n) => RangeAsk::Part(len.saturating_sub(n), len - 1),
            None => RangeAsk::Whole,
        },
        (first, "") => match number(first) {
            Some(f) if f < len => RangeAsk::Part(f, len - 1),
            Some(_) => RangeAsk::Unsatisfiable,
            None => RangeAsk::Whole,
        },
        (first, last) => match (number(first), number(last)) {
            (Some(f), Some(l)) if f > l => RangeAsk::Whole,
            (Some(f), Some(_)) if f >= len => RangeAsk::Unsatisfiable,
            (Some(f), Some(l)) => RangeAsk::Part(f, l.min(len - 1)),
            _ => RangeAsk::Whole,
        },
    }
}

/// Sends file `p` (its whole, or the range asked for), streamed from disk; with
/// `head_only`, the headers alone.
fn send_file(
    stream: &mut TcpStream,
    p: &Path,
    range: Option<&str>,
    head_only: bool,
    wire: Option<&Wire>,
) -> std::io::Result<()> {
    use std::io::{Seek, SeekFrom};
    let Ok(mut file) = std::fs::File::open(p) else {
        return respond(stream, "404 Not Found", "text/plain", b"not found\n");
    };
    let len = file.metadata()?.len();
    let (status, start, count, content_range) = match range_of(range, len) {
        RangeAsk::Whole => ("200 OK", 0, len, None),
        RangeAsk::Part(a, b) => ("206 Partial Content", a, b - a + 1, Some(format!("bytes {a}-{b}/{len}"))),
        RangeAsk::Unsatisfiable => {
            let head = format!(
                "HTTP/1.1 416 Range Not Satisfiable\r\nContent-Range: bytes */{len}\r\nAccept-Ranges: bytes\r\n\
                 Content-Length: 0\r\nAccess-Control-Allow-Origin: *\r\nConnection: close\r\n\r\n"
            );
            stream.write_all(head.as_bytes())?;
            return stream.flush();
        }
    };
    let mut head = format!(
        "HTTP/1.1 {status}\r\nContent-Type: {}\r\nContent-Length: {count}\r\nAccept-Ranges: bytes\r\n\
         Cache-Control: no-store\r\nAccess-Control-Allow-Origin: *\r\n\
         Access-Control-Expose-Headers: Content-Range, Content-Length, Accept-Ranges\r\nConnection: close\r\n",
        content_type(p)
    );
    if let Some(r) = content_range {
        head.push_str(&format!("Content-Range: {r}\r\n"));
    }
    head.push_str("\r\n");
    stream.write_all(head.as_bytes())?;
    if !head_only {
        file.seek(SeekFrom::Start(start))?;
        let mut body = file.take(count);
        match wire {
            None => {
                std::io::copy(&mut body, stream)?;
            }
            Some(w) => {
                // In chunks, each after the link has carried it.
                let mut chunk = vec![0u8; 16 << 10];
                loop {
                    let n = body.read(&mut chunk)?;
                    if n == 0 {
                        break;
                    }
                    w.send(n);
                    stream.write_all(&chunk[..n])?;
                }
            }
        }
    }
    stream.flush()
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
    use super::{file_of, range_of, RangeAsk};
    use std::path::Path;

    #[test]
    fn ranges_are_read_as_rfc_9110_asks() {
        use RangeAsk::*;
        let r = |h: &str| range_of(Some(h), 100);
        assert_eq!(range_of(None, 100), Whole);
        assert_eq!(r("bytes=0-9"), Part(0, 9));
        assert_eq!(r("bytes=90-200"), Part(90, 99), "the end is clamped");
        assert_eq!(r("bytes=95-"), Part(95, 99));
        assert_eq!(r("bytes=-10"), Part(90, 99));
        assert_eq!(r("bytes=-500"), Part(0, 99), "a suffix longer than the file is all of it");
        assert_eq!(r("bytes=100-"), Unsatisfiable);
        assert_eq!(r("bytes=150-160"), Unsatisfiable);
        assert_eq!(r("bytes=-0"), Unsatisfiable);
        assert_eq!(range_of(Some("bytes=0-"), 0), Unsatisfiable, "no byte of an empty file");
        for ignored in ["bytes=9-2", "bytes=a-b", "bytes=0-1,5-6", "items=0-1", "bytes=", "bytes=-", "bytes=1"] {
            assert_eq!(r(ignored), Whole, "{ignored}");
        }
    }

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
