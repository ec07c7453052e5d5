//! `protrude web`: the export writes a site, `--serve` serves it, and bad input (an
//! unknown scene or method, an output folder that exists, a port in use) is one
//! clear line and exit status 1. The page itself is tested in a browser by
//! `protrude-web`'s `tests/browser.rs`.

use protrude_test_support::scratch;
use std::io::{Read, Write};
use std::net::{TcpListener, TcpStream};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn protrude(args: &[&str]) -> (Option<i32>, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_protrude")).args(args).output().expect("run protrude");
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// `protrude args` exits 1 with one line on stderr holding every needle.
fn fails_with(args: &[&str], needles: &[&str]) {
    let (code, _, stderr) = protrude(args);
    assert_eq!(code, Some(1), "protrude {args:?}: exit {code:?}, stderr: {stderr}");
    let lines: Vec<&str> = stderr.lines().filter(|l| !l.starts_with("adapter:")).collect();
    assert_eq!(lines.len(), 1, "protrude {args:?}: expected one line, got: {stderr}");
    for n in needles {
        assert!(lines[0].contains(n), "protrude {args:?}: expected '{n}' in: {stderr}");
    }
}

#[test]
fn bad_input_is_one_clear_line_and_exit_1() {
    let dir = scratch("bad");
    let out = dir.join("site");
    let o = out.to_str().unwrap();
    fails_with(&["web", "--scene", "atlantis", "--out", o], &["atlantis", "box, block, city"]);
    fails_with(&["web", "--scene", "box", "--method", "raytrace", "--out", o], &["raytrace", "protruded-exact"]);
    assert!(!out.exists(), "nothing is written for bad input");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    fails_with(&["web", "--scene", "box", "--out", o], &["already exists", "--force"]);
    // --force replaces an earlier export, never a folder of other files.
    fails_with(&["web", "--scene", "box", "--out", o, "--force"], &["not an earlier export"]);
    assert!(out.join("notes.txt").is_file());
    fails_with(&["web", "--serve", "--out", dir.join("nothing").to_str().unwrap()], &["no exported page"]);
}

#[test]
fn export_then_serve() {
    let dir = scratch("serve");
    let out = dir.join("site");
    let o = out.to_str().unwrap();
    let (code, stdout, stderr) = protrude(&["web", "--scene", "box", "--out", o]);
    assert_eq!(code, Some(0), "{stderr}");
    assert!(stdout.contains("wrote"), "{stdout}");
    for f in ["index.html", "app.js", "scene.json", "shaders/protruded_exact.wgsl", "textures/heightmap-0.png"] {
        assert!(out.join(f).is_file(), "the site has no {f}");
    }
    let (code, _, stderr) = protrude(&["web", "--scene", "box", "--out", o, "--force"]);
    assert_eq!(code, Some(0), "--force replaces an earlier export: {stderr}");

    // A port in use is refused in one line.
    let taken = TcpListener::bind("127.0.0.1:0").unwrap();
    let port = taken.local_addr().unwrap().port().to_string();
    fails_with(&["web", "--serve", "--out", o, "--port", &port], &["port", &port, "in use"]);
    drop(taken);

    // A free port serves the page.
    let free = TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
    let mut child = Command::new(env!("CARGO_BIN_EXE_protrude"))
        .args(["web", "--serve", "--out", o, "--port", &free.to_string()])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    let page = loop {
        if let Ok(mut s) = TcpStream::connect(("127.0.0.1", free)) {
            s.write_all(b"GET / HTTP/1.1\r\nHost: x\r\n\r\n").unwrap();
            let mut text = String::new();
            s.read_to_string(&mut text).unwrap();
            break text;
        }
        assert!(start.elapsed() < Duration::from_secs(20), "the server never answered");
        std::thread::sleep(Duration::from_millis(50));
    };
    let _ = child.kill();
    let _ = child.wait();
    assert!(page.starts_with("HTTP/1.1 200") && page.contains("<canvas id=\"view\">"), "{page}");
}

/// `protrude web --scene FILE.pmtiles`: a page that streams the tileset, the archive
/// placed beside it (or named by `--tiles-url`, then not copied); options that do not
/// apply to a tileset, and a missing archive, are one clear line.
#[test]
fn a_tileset_exports_a_streaming_page() {
    let dir = scratch("tileset");
    let archive = dir.join("block.pmtiles");
    let a = archive.to_str().unwrap();
    let (code, _, stderr) = protrude(&["tiles", "build", "block", "--out", a, "--tile-side", "64"]);
    assert_eq!(code, Some(0), "{stderr}");
    let out = dir.join("site");
    let o = out.to_str().unwrap();
    let (code, stdout, stderr) = protrude(&["web", "--scene", a, "--out", o]);
    assert_eq!(code, Some(0), "{stderr}");
    assert!(stdout.contains("streaming block.pmtiles"), "{stdout}");
    for f in ["index.html", "app.js", "lod.js", "stream.js", "pmtiles.js", "tile.js", "scene.json", "block.pmtiles"] {
        assert!(out.join(f).is_file(), "the site has no {f}");
    }
    assert!(!out.join("textures/heightmap-0.png").exists(), "a tileset's page downloads no whole textures");
    assert_eq!(std::fs::read(out.join("block.pmtiles")).unwrap(), std::fs::read(&archive).unwrap());
    let json: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("scene.json")).unwrap()).unwrap();
    assert_eq!(json["tileset"]["archive"], "block.pmtiles");
    assert_eq!(json["methods"].as_array().unwrap().len(), 1, "a tileset streams with protruded-exact alone");
    assert_eq!(json["methods"][0]["constants"]["STREAMED"], 1.0);
    // Named by URL: nothing copied.
    let elsewhere = dir.join("elsewhere");
    let url = "https://tiles.example.org/block.pmtiles";
    let (code, _, stderr) = protrude(&["web", "--scene", a, "--out", elsewhere.to_str().unwrap(), "--tiles-url", url]);
    assert_eq!(code, Some(0), "{stderr}");
    assert!(!elsewhere.join("block.pmtiles").exists());
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(elsewhere.join("scene.json")).unwrap()).unwrap();
    assert_eq!(json["tileset"]["archive"], url);
    let o2 = dir.join("o2");
    let o2 = o2.to_str().unwrap();
    fails_with(&["web", "--scene", "box", "--out", o2, "--tiles-url", url], &["--tiles-url", ".pmtiles"]);
    fails_with(&["web", "--scene", a, "--out", o2, "--tile-texels", "128"], &["--tile-texels", "tileset"]);
    let missing = dir.join("missing.pmtiles");
    fails_with(&["web", "--scene", missing.to_str().unwrap(), "--out", o2], &["missing.pmtiles"]);
    fails_with(&["web", "--scene", a, "--out", o], &["already exists", "--force"]);
}
