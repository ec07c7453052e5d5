//! `protrude web --serve` over real sockets: whole files, byte ranges (206 with
//! `Content-Range`), a range past the end (416), ranges it ignores (200), HEAD, and paths
//! outside the folder.

use protrude_web::Server;
use std::io::{Read, Write};
use std::net::TcpStream;

/// One request; the status line, the headers (lower-case names) and the body.
fn get(port: u16, method: &str, path: &str, range: Option<&str>) -> (String, Vec<(String, String)>, Vec<u8>) {
    let mut s = TcpStream::connect(("127.0.0.1", port)).unwrap();
    let range = range.map(|r| format!("Range: {r}\r\n")).unwrap_or_default();
    write!(s, "{method} {path} HTTP/1.1\r\nHost: 127.0.0.1\r\n{range}\r\n").unwrap();
    let mut raw = Vec::new();
    s.read_to_end(&mut raw).unwrap();
    let split = raw.windows(4).position(|w| w == b"\r\n\r\n").expect("a header block");
    let head = String::from_utf8(raw[..split].to_vec()).unwrap();
    let mut lines = head.lines();
    let status = lines.next().unwrap().to_owned();
    let headers = lines
        .filter_map(|l| l.split_once(':'))
        .map(|(k, v)| (k.trim().to_ascii_lowercase(), v.trim().to_owned()))
        .collect();
    (status, headers, raw[split + 4..].to_vec())
}

fn header<'a>(headers: &'a [(String, String)], name: &str) -> Option<&'a str> {
    headers.iter().find(|(k, _)| k == name).map(|(_, v)| v.as_str())
}

/// A folder of its own for test `name` (in the system's temp dir), holding a page and
/// `file` with `data`.
fn site(name: &str, file: &str, data: &[u8]) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("protrude-web-serve-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("index.html"), "<!doctype html>").unwrap();
    std::fs::write(dir.join(file), data).unwrap();
    dir
}

#[test]
fn files_are_served_whole_and_by_byte_ranges() {
    let data: Vec<u8> = (0..10_000u32).map(|i| (i * 7 % 251) as u8).collect();
    let dir = site("ranges", "city.pmtiles", &data);
    let server = Server::start(&dir, 0).unwrap();
    let port = server.port();

    let (status, h, body) = get(port, "GET", "/city.pmtiles", None);
    assert!(status.contains("200"), "{status}");
    assert_eq!(header(&h, "accept-ranges"), Some("bytes"));
    assert_eq!(header(&h, "content-length"), Some("10000"));
    assert!(body == data);

    for (range, start, end) in [
        ("bytes=100-199", 100, 199),
        ("bytes=9990-20000", 9990, 9999),
        ("bytes=-16", 9984, 9999),
        ("bytes=5000-", 5000, 9999),
    ] {
        let (status, h, body) = get(port, "GET", "/city.pmtiles", Some(range));
        assert!(status.contains("206"), "{range}: {status}");
        assert_eq!(header(&h, "content-range"), Some(format!("bytes {start}-{end}/10000").as_str()), "{range}");
        assert_eq!(header(&h, "content-length"), Some((end - start + 1).to_string().as_str()));
        assert!(body == data[start..=end], "{range}");
    }

    let (status, h, body) = get(port, "GET", "/city.pmtiles", Some("bytes=10000-10010"));
    assert!(status.contains("416"), "{status}");
    assert_eq!(header(&h, "content-range"), Some("bytes */10000"));
    assert!(body.is_empty());

    for ignored in ["bytes=0-1,5-6", "bytes=20-10", "lines=1-2"] {
        let (status, _, body) = get(port, "GET", "/city.pmtiles", Some(ignored));
        assert!(status.contains("200") && body == data, "{ignored}: {status}");
    }

    let (status, h, body) = get(port, "HEAD", "/city.pmtiles", Some("bytes=0-99"));
    assert!(status.contains("206") && body.is_empty(), "{status}");
    assert_eq!(header(&h, "content-length"), Some("100"));

    let (status, _, _) = get(port, "GET", "/../city.pmtiles", None);
    assert!(status.contains("404"), "{status}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Over a slow [`protrude_web::Link`], the bytes are the same and take at least the
/// link's time: every connection shares the bandwidth, each waits the latency. (A lower
/// bound only: a sleep is never shorter, whatever the machine's load.)
#[test]
fn a_slow_link_carries_the_same_bytes_no_faster_than_it_allows() {
    use protrude_web::Link;
    use std::time::{Duration, Instant};
    let data: Vec<u8> = (0..200_000u32).map(|i| (i * 13 % 251) as u8).collect();
    let dir = site("link", "a.bin", &data);
    // 8 Mbit/s: a megabyte a second; 20 ms before each answer.
    let link = Link::new(8.0, 20.0).unwrap();
    let server = Server::start_with(&dir, 0, Some(link)).unwrap();
    let port = server.port();
    let start = Instant::now();
    let both = [0, 1].map(|_| std::thread::spawn(move || get(port, "GET", "/a.bin", Some("bytes=0-99999")).2));
    for t in both {
        assert!(t.join().unwrap() == data[..100_000], "the bytes over the link are the file's");
    }
    // Two answers of 100 kB share 1 MB/s: 0.2 s at least.
    assert!(start.elapsed() >= Duration::from_millis(200), "{:?}", start.elapsed());
    for (mbps, ms) in [(0.0, 10.0), (-1.0, 0.0), (f64::NAN, 0.0), (1.0, -5.0)] {
        assert!(Link::new(mbps, ms).is_err(), "{mbps} Mbit/s, {ms} ms");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
