//! `protrude tiles` from the command line: build, info, render from a tileset as from its
//! source, shards merged and the Dask run identical to one build, and bad input refused.

use protrude_test_support::scratch;
use std::path::Path;
use std::process::{Command, Output};

fn protrude(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_protrude")).current_dir(dir).args(args).output().expect("run protrude")
}

fn ok(out: &Output) -> String {
    assert!(out.status.success(), "stderr: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn fails(out: &Output) -> String {
    assert_eq!(out.status.code(), Some(1), "stdout: {}", String::from_utf8_lossy(&out.stdout));
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(stderr.trim().lines().count(), 1, "one error line: {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    stderr
}

#[test]
fn a_tileset_renders_as_its_source_scene() {
    let dir = scratch("tiles-render");
    ok(&protrude(
        &dir,
        &["tiles", "build", "block", "--out", "block.pmtiles", "--tile-side", "64", "--quality", "lossless"],
    ));
    let info: serde_json::Value =
        serde_json::from_str(&ok(&protrude(&dir, &["tiles", "info", "block.pmtiles", "--json"]))).unwrap();
    assert_eq!(info["meta"]["format"], "protrude-tileset");
    assert!(info["levels"].as_array().unwrap().len() >= 2, "{info}");
    let text = ok(&protrude(&dir, &["tiles", "info", "block.pmtiles"]));
    assert!(text.contains("levels") && text.contains("bytes"), "{text}");
    for (scene, png) in [("block", "a.png"), ("block.pmtiles", "b.png")] {
        let out = protrude(&dir, &["render", "--scene", scene, "--size", "96x72", "--out", png]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        if !out.status.success()
            && stderr.contains("no GPU adapter")
            && std::env::var("PROTRUDE_REQUIRE_BACKENDS").is_err()
        {
            eprintln!("skipped: {stderr}");
            return;
        }
        ok(&out);
    }
    let (a, b) =
        (image::open(dir.join("a.png")).unwrap().to_rgba8(), image::open(dir.join("b.png")).unwrap().to_rgba8());
    assert!(a == b, "a lossless tileset of the block scene renders as the scene");
}

#[test]
fn the_seed_picks_the_generated_city() {
    let dir = scratch("tiles-seed");
    ok(&protrude(&dir, &["tiles", "build", "city", "--out", "a.pmtiles", "--quality", "50"]));
    ok(&protrude(&dir, &["tiles", "build", "city", "--seed", "7", "--out", "b.pmtiles", "--quality", "50"]));
    ok(&protrude(&dir, &["tiles", "build", "city", "--seed", "7", "--out", "c.pmtiles", "--quality", "50"]));
    let read = |f: &str| std::fs::read(dir.join(f)).unwrap();
    assert!(read("a.pmtiles") != read("b.pmtiles"), "--seed changes the city");
    assert!(read("b.pmtiles") == read("c.pmtiles"), "the same seed gives the same bytes");
}

#[test]
fn real_geotiffs_build_tilesets() {
    let dir = scratch("tiles-real");
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data");
    for (k, file) in ["rasterio-byte.tif", "rasterio-float-nodata.tif"].iter().enumerate() {
        let out = format!("real-{k}.pmtiles");
        let path = data.join(file);
        ok(&protrude(&dir, &["tiles", "build", path.to_str().unwrap(), "--out", &out, "--tile-side", "16"]));
        let info: serde_json::Value =
            serde_json::from_str(&ok(&protrude(&dir, &["tiles", "info", &out, "--json"]))).unwrap();
        assert_eq!(info["meta"]["sources"][0], *file, "sources are file names: {info}");
        assert!(info["meta"]["crs"]["name"].as_str().is_some_and(|c| !c.is_empty()), "{info}");
    }
}

#[test]
fn an_osm_extract_drawn_tile_by_tile_is_its_import() {
    let dir = scratch("tiles-osm");
    let pbf = protrude_osm::shipped::helsinki_path();
    let pbf = pbf.to_str().unwrap();
    let common = ["--tile-side", "256", "--quality", "lossless"];
    let build =
        |source: &str, out: &str| protrude(&dir, &[&["tiles", "build", source, "--out", out][..], &common].concat());
    let out = build(pbf, "osm.pbf.pmtiles");
    ok(&out);
    assert!(String::from_utf8_lossy(&out.stderr).contains("buildings"), "the import's report on stderr");
    ok(&protrude(&dir, &["import-osm", pbf, "--out", "scene"]));
    ok(&build("scene/scene.toml", "scene.pmtiles"));
    let (a, b) = (
        protrude::tileset::Archive::open(&dir.join("osm.pbf.pmtiles")).unwrap(),
        protrude::tileset::Archive::open(&dir.join("scene.pmtiles")).unwrap(),
    );
    let (ea, eb) = (a.entries().unwrap(), b.entries().unwrap());
    assert_eq!(ea.len(), eb.len());
    assert!(ea.len() > 20, "several levels of tiles: {}", ea.len());
    for (x, y) in ea.iter().zip(&eb) {
        assert_eq!(x.tile_id, y.tile_id);
        assert!(a.entry_bytes(x).unwrap() == b.entry_bytes(y).unwrap(), "tile {}", x.tile_id);
    }
    assert_eq!(a.meta().sources, ["helsinki.osm.pbf"]);
    assert_eq!((a.meta().geo, &a.meta().attribution), (b.meta().geo, &b.meta().attribution));
}

#[cfg(unix)]
#[test]
fn ctrl_c_stops_a_build_and_leaves_nothing_behind() {
    let dir = scratch("tiles-interrupt");
    for signal in ["-INT", "-TERM"] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_protrude"))
            .current_dir(&dir)
            .args(["tiles", "build", "city", "--city-km", "4", "--out", "c.pmtiles", "--jobs", "2"])
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .expect("run protrude");
        // Once the build has started writing (its hidden spool exists), interrupt it.
        let started = std::time::Instant::now();
        while !dir.join(".c.pmtiles.spool").exists() {
            assert!(started.elapsed().as_secs() < 120, "the build never started writing");
            assert!(child.try_wait().unwrap().is_none(), "the build ended before it was interrupted");
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
        let kill = Command::new("kill").args([signal, &child.id().to_string()]).status().expect("run kill");
        assert!(kill.success());
        let out = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(130), "{signal}: {stderr}");
        assert!(stderr.contains("interrupted"), "{stderr}");
        let left: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert!(left.is_empty(), "{signal} left {left:?}");
    }
}

#[test]
fn shards_from_the_command_line_merge_to_one_build() {
    let dir = scratch("tiles-shards");
    let common = ["--tile-side", "32", "--quality", "80"];
    let build = |extra: &[&str]| protrude(&dir, &[&["tiles", "build", "box"][..], &common, extra].concat());
    ok(&build(&["--out", "one.pmtiles"]));
    for i in 1..=3 {
        let part = format!("part{i}.pmtiles");
        let shard = format!("{i}/3");
        ok(&build(&["--out", &part, "--shard", &shard]));
    }
    ok(&protrude(
        &dir,
        &["tiles", "merge", "part3.pmtiles", "part1.pmtiles", "part2.pmtiles", "--out", "merged.pmtiles"],
    ));
    assert!(std::fs::read(dir.join("one.pmtiles")).unwrap() == std::fs::read(dir.join("merged.pmtiles")).unwrap());
}

#[test]
fn the_dask_run_on_a_local_cluster_matches_one_build() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let python = root.join("target/dask-venv/bin/python");
    if !python.exists() {
        assert!(
            std::env::var("PROTRUDE_REQUIRE_DASK").is_err(),
            "PROTRUDE_REQUIRE_DASK is set but {} is missing (scripts/setup.sh installs it)",
            python.display()
        );
        eprintln!("skipped: no Dask venv at {}", python.display());
        return;
    }
    let dir = scratch("tiles-dask");
    ok(&protrude(&dir, &["tiles", "build", "box", "--out", "one.pmtiles", "--tile-side", "32"]));
    let out = Command::new(&python)
        .current_dir(&dir)
        .arg(root.join("scripts/tiles-dask.py"))
        .args([
            "box",
            "--out",
            "dask.pmtiles",
            "--shards",
            "3",
            "--workers",
            "2",
            "--binary",
            env!("CARGO_BIN_EXE_protrude"),
        ])
        .args(["--", "--tile-side", "32"])
        .output()
        .expect("run python");
    let report: serde_json::Value = serde_json::from_str(&ok(&out)).expect("the script reports JSON");
    assert_eq!(report["shards"], 3);
    assert!(std::fs::read(dir.join("one.pmtiles")).unwrap() == std::fs::read(dir.join("dask.pmtiles")).unwrap());
    assert!(!dir.join("dask.pmtiles.parts").exists(), "the parts are cleaned up");
}

#[test]
fn bad_input_is_one_line_naming_what_is_wrong() {
    let dir = scratch("tiles-bad");
    let e = fails(&protrude(&dir, &["tiles", "build", "no-such.tif", "--out", "x.pmtiles"]));
    assert!(e.contains("no-such.tif"), "{e}");
    let e = fails(&protrude(&dir, &["tiles", "build", "box", "--city-km", "4", "--out", "x.pmtiles"]));
    assert!(e.contains("--city-km"), "{e}");
    let e = fails(&protrude(&dir, &["tiles", "build", "city", "--city-km", "0", "--out", "x.pmtiles"]));
    assert!(e.contains("city"), "{e}");
    let e = fails(&protrude(&dir, &["tiles", "build", "box", "--quality", "101", "--out", "x.pmtiles"]));
    assert!(e.contains("quality"), "{e}");
    let e = fails(&protrude(&dir, &["tiles", "build", "box", "--tile-side", "100", "--out", "x.pmtiles"]));
    assert!(e.contains("tile side"), "{e}");
    let out = protrude(&dir, &["tiles", "build", "box", "--shard", "0/3", "--out", "x.pmtiles"]);
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("I/N"));
    std::fs::write(dir.join("junk.pmtiles"), b"not an archive at all, but long enough to have a header of 127 bytes ........................................................").unwrap();
    let e = fails(&protrude(&dir, &["tiles", "info", "junk.pmtiles"]));
    assert!(e.contains("junk.pmtiles") && e.contains("PMTiles"), "{e}");
    let e = fails(&protrude(&dir, &["render", "--scene", "junk.pmtiles", "--size", "32x24"]));
    assert!(e.contains("junk.pmtiles"), "{e}");
    assert!(!dir.join("x.pmtiles").exists(), "nothing half-written is left");
    // A whole tileset is not a shard's part.
    ok(&protrude(&dir, &["tiles", "build", "box", "--out", "ok.pmtiles"]));
    let e = fails(&protrude(&dir, &["tiles", "merge", "ok.pmtiles", "--out", "m.pmtiles"]));
    assert!(e.contains("ok.pmtiles") && e.contains("shard"), "{e}");
}

#[test]
fn a_tileset_streamed_renders_and_compares_against_its_full_resolution_truth() {
    let dir = scratch("tiles-stream");
    ok(&protrude(
        &dir,
        &["tiles", "build", "block", "--out", "block.pmtiles", "--tile-side", "32", "--quality", "lossless"],
    ));
    let out = protrude(&dir, &["render", "--scene", "block.pmtiles", "--stream", "--size", "96x72", "--out", "s.png"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    if !out.status.success() && stderr.contains("no GPU adapter") && std::env::var("PROTRUDE_REQUIRE_BACKENDS").is_err()
    {
        eprintln!("skipped: {stderr}");
        return;
    }
    let text = ok(&out);
    assert!(text.contains("streamed: tiles drawn") && text.contains("cache slots resident"), "{text}");
    assert!(dir.join("s.png").exists());
    // At no error every tile in view is at level 0: the exact method matches the truth
    // traced from level 0, class for class.
    let json = ok(&protrude(
        &dir,
        &[
            "compare",
            "--scene",
            "block.pmtiles",
            "--stream",
            "--max-error",
            "0",
            "--size",
            "96x72",
            "--methods",
            "protruded-exact",
            "--repeat",
            "0",
            "--json",
            "--out",
            "c.png",
        ],
    ));
    let report: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(report["methods"][0]["coverage_mismatch"], 0.0, "{report}");
    let stream = &report["stream"];
    let drawn = stream["tiles_drawn"].as_array().unwrap();
    assert!(drawn[0].as_u64().unwrap() > 0 && drawn[1..].iter().all(|n| n == 0), "{stream}");
    assert!(stream["gpu_bytes"].as_u64().unwrap() <= stream["cache_bytes"].as_u64().unwrap(), "{stream}");
    assert!(stream["peak_memory_bytes"].as_u64().is_some_and(|b| b > 0), "{stream}");
    // What streaming refuses, each in one line naming the option.
    let e = fails(&protrude(&dir, &["render", "--scene", "block", "--stream", "--out", "x.png"]));
    assert!(e.contains("--stream") && e.contains(".pmtiles"), "{e}");
    let e = fails(&protrude(&dir, &["render", "--scene", "block.pmtiles", "--stream", "--cache-mib", "0"]));
    assert!(e.contains("--cache-mib"), "{e}");
    let e = fails(&protrude(&dir, &["render", "--scene", "block.pmtiles", "--stream", "--max-error", "-1"]));
    assert!(e.contains("--max-error"), "{e}");
    let e = fails(&protrude(&dir, &["render", "--scene", "block.pmtiles", "--stream", "--method", "mesh"]));
    assert!(e.contains("protruded-exact"), "{e}");
}
