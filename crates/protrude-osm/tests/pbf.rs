//! The PBF layer: the real Helsinki extract, files written by the test PBF writer, and
//! bad files (missing, empty, not PBF, truncated, corrupt, malformed, no buildings),
//! each of which must give an error naming the file, never a panic.

mod common;

use common::{helsinki, scratch, Synth};
use protrude::import::Error as ImportError;
use protrude_osm::model::{MemberKind, OsmData};
use protrude_osm::{import_file, no_progress, pbf, Error, ImportOptions, Progress, SkipReason, Stage};
use protrude_test_support::pbf as pbf_writer;
use std::path::Path;

fn read_err(path: &Path) -> Error {
    match pbf::read(path, &mut no_progress) {
        Ok(d) => panic!("{} read fine ({} ways)", path.display(), d.ways.len()),
        Err(e) => e,
    }
}

/// The error names the file.
fn names_file(e: &Error, path: &Path) {
    let name = path.file_name().unwrap().to_string_lossy();
    assert!(e.to_string().contains(&*name), "'{e}' does not name {name}");
}

#[test]
fn helsinki_counts_match_the_extracts_description() {
    let mut stages = Vec::new();
    let data = pbf::read(&helsinki(), &mut |p: Progress| stages.push(p)).unwrap();
    assert_eq!(data.source, "helsinki.osm.pbf");
    assert!(data.warnings.is_empty(), "{:?}", data.warnings);
    // Progress: the scan ends at the file's size, every pass reaches its total.
    let len = std::fs::metadata(helsinki()).unwrap().len();
    assert_eq!(stages.iter().rfind(|p| p.stage == Stage::ScanFile).map(|p| p.done), Some(len));
    for stage in [Stage::ReadWays, Stage::ReadNodes] {
        let last = stages.iter().rfind(|p| p.stage == stage).unwrap();
        assert_eq!(last.done, last.total);
    }

    let city = protrude_osm::build_city(&data, &ImportOptions::default(), &mut no_progress).unwrap();
    let r = &city.report;
    // data/README.md: 572 buildings, 34 with `height`, 232 with only `building:levels`,
    // 306 with neither. Those counts are of the complete elements tagged `building` or
    // `building:part`. Here: 444 buildings + 126 parts drawn, and 2 closed ways skipped as
    // duplicates of the multipolygons they are the outer ring of (one with levels, one
    // with neither): 444 + 126 + 2 = 572, 34 = 34, 231 + 1 = 232, 305 + 1 = 306.
    assert_eq!((r.buildings, r.from_ways, r.from_relations, r.parts), (444, 383, 61, 126), "{r}");
    assert_eq!((r.measured, r.estimated, r.defaulted), (34, 231, 305), "{r}");
    assert_eq!(r.skipped.get(&SkipReason::DuplicateOfRelation), Some(&2), "{r}");
    // Buildings cut by the extract's border lack nodes; the README leaves them out too.
    assert_eq!(r.skipped.get(&SkipReason::MissingNodes), Some(&60), "{r}");
    assert_eq!(r.skipped_total(), 62, "{r}");
    assert_eq!(r.max_height_m, 70.0);
    assert_eq!(r.heightmap_size, [1051, 1696]);
    assert!(r.streets > 1000 && r.green_areas > 50 && r.water_areas > 0, "{r}");
    let origin = r.origin.unwrap();
    assert!((origin.lat - 60.1716).abs() < 0.001 && (origin.lon - 24.9443).abs() < 0.001, "{origin:?}");
}

#[test]
fn helsinki_imports_into_a_scene_the_renderer_loads() {
    let dir = scratch("helsinki");
    let report = import_file(&helsinki(), &dir, &ImportOptions::default(), &mut no_progress).unwrap();
    let names: Vec<String> =
        report.files.iter().map(|f| f.file_name().unwrap().to_string_lossy().into_owned()).collect();
    assert_eq!(names, ["scene.toml", "heightmap.png", "texture.png", "facade.png"]);
    let scene = protrude::scene::file::load(&dir.join("scene.toml")).unwrap();
    assert_eq!(scene.height_scale(), 70.0);
    assert_eq!((scene.heightfield.width(), scene.heightfield.height()), (1051, 1696));
    assert!(scene.heightfield.width() <= 2048 && scene.heightfield.height() <= 2048);
    assert_eq!(scene.base.size(), glam::Vec2::new(1051.0, 1696.0));
    assert_eq!(scene.base.min, -scene.base.max);
    assert_eq!(scene.attribution.as_deref(), Some("© OpenStreetMap contributors, ODbL 1.0"));
    let facade = scene.facade_map.as_ref().unwrap();
    let covered = scene.heightfield.values().iter().filter(|&&v| v > 0.0).count();
    let styled = facade.texels().iter().filter(|t| t[0] > 0).count();
    assert_eq!(covered, styled, "every building texel has a facade style and only those");
    let styles = protrude::facade::FACADE_STYLES as u8;
    assert!(facade.texels().iter().all(|t| t[0] <= styles && t[3] == 255 && (t[0] == 0 || (25..=60).contains(&t[1]))));
    // Buildings cover a good part of the city centre.
    let share = covered as f64 / scene.heightfield.values().len() as f64;
    assert!(share > 0.2 && share < 0.6, "{share}");
    // The tallest texel lies on the footprint tagged 70 m (Hotel Torni, in Kamppi): the
    // images are placed and oriented (row 0 north) as the nodes are.
    let data = pbf::read(&helsinki(), &mut no_progress).unwrap();
    let torni = data.ways.iter().find(|w| w.tags.get("height").and_then(|h| h.parse::<f64>().ok()) == Some(70.0));
    let torni = torni.expect("a way tagged height=70");
    let n = torni.nodes.len() as f64 - 1.0;
    let (lat, lon) =
        torni.nodes[1..].iter().fold((0.0, 0.0), |(a, b), id| (a + data.nodes[id].lat, b + data.nodes[id].lon));
    let centre = protrude_osm::LatLon { lat: lat / n, lon: lon / n };
    let (w, h) = (scene.heightfield.width(), scene.heightfield.height());
    let tops: Vec<glam::Vec2> = (0..h)
        .flat_map(|j| (0..w).map(move |i| (i, j)))
        .filter(|&(i, j)| scene.heightfield.at(i, j) == 1.0)
        .map(|(i, j)| scene.base.world(glam::Vec2::new((i as f32 + 0.5) / w as f32, (j as f32 + 0.5) / h as f32)))
        .collect();
    let mean = tops.iter().sum::<glam::Vec2>() / tops.len() as f32;
    let projection = protrude::scene::geo::Projection::new(report.origin.unwrap());
    let off = mean.as_dvec2() - projection.project(centre);
    assert!(off.length() < 3.0, "the tallest texels are {:.1} m off the 70 m building's centre", off.length());
    let text = std::fs::read_to_string(dir.join("scene.toml")).unwrap();
    assert!(text.contains("attribution = \"© OpenStreetMap contributors, ODbL 1.0\""), "{text}");
    let display = report.to_string();
    let more = format!("and {} more", report.warnings.len() - protrude::import::report::WARNINGS_SHOWN);
    assert!(display.contains("444 buildings") && display.contains(&more), "{display}");
}

#[test]
fn a_file_from_the_test_writer_reads_back_with_dense_and_plain_nodes() {
    for dense in [true, false] {
        let mut s = Synth::new("x");
        let ring = s.rect(60.17, 24.94, 20.0, 20.0);
        s.way(&ring, &[("building", "yes"), ("height", "12 m"), ("name", "dropped")]);
        let outer = s.rect(60.1705, 24.94, 30.0, 30.0);
        let a = s.way(&outer[0..3], &[]);
        let b = s.way(&outer[2..5], &[]);
        let id = s.id();
        s.multipolygon(id, &[(a, "outer"), (b, "outer")], &[("building", "yes")]);
        let c = s.node(60.1699, 24.9395);
        let d = s.node(60.1699, 24.9405);
        s.way(&[c, d], &[("highway", "footway"), ("surface", "paving_stones")]);
        let unused = s.node(61.0, 25.0);
        let unrelated = s.way(&[unused, c], &[("barrier", "fence")]);
        let dir = scratch(&format!("writer-{dense}"));
        let path = dir.join("small.osm.pbf");
        std::fs::write(&path, s.encode(dense)).unwrap();

        let data = pbf::read(&path, &mut no_progress).unwrap();
        assert_eq!(data.relations.len(), 1);
        assert_eq!(
            data.relations[0].members.iter().map(|m| (m.kind, m.id)).collect::<Vec<_>>(),
            [(MemberKind::Way, a), (MemberKind::Way, b)]
        );
        let kept: Vec<i64> = data.ways.iter().map(|w| w.id).collect();
        assert!(kept.contains(&a) && kept.contains(&b) && !kept.contains(&unrelated), "{kept:?}");
        let building = data.ways.iter().find(|w| w.tags.get("height").is_some()).unwrap();
        assert_eq!(building.tags.get("height"), Some("12 m"));
        assert_eq!(building.tags.get("name"), None, "only the keys the importer reads are kept");
        assert!(!data.nodes.contains_key(&unused), "nodes no kept way uses are dropped");
        let p = data.nodes[&c];
        assert!((p.lat - 60.1699).abs() < 1e-7 && (p.lon - 24.9395).abs() < 1e-7, "{p:?}");

        let report = import_file(&path, &dir.join("out"), &ImportOptions::default(), &mut no_progress).unwrap();
        assert_eq!((report.buildings, report.measured, report.streets), (2, 1, 1), "{report}");
    }
}

#[test]
fn a_pbf_without_buildings_is_an_error_saying_so() {
    let mut s = Synth::new("x");
    let ring = s.rect(60.17, 24.94, 50.0, 50.0);
    s.way(&ring, &[("leisure", "park")]);
    let a = s.node(60.17, 24.93);
    let b = s.node(60.17, 24.95);
    s.way(&[a, b], &[("highway", "primary")]);
    let dir = scratch("no-buildings");
    let path = dir.join("park-only.osm.pbf");
    std::fs::write(&path, s.encode(true)).unwrap();
    let e = import_file(&path, &dir.join("out"), &ImportOptions::default(), &mut no_progress).unwrap_err();
    assert!(matches!(e, Error::NoBuildings { .. }), "{e}");
    names_file(&e, &path);
    assert!(e.to_string().contains("no buildings found"), "{e}");
    assert!(!dir.join("out").join("scene.toml").exists());
}

#[test]
fn a_missing_file_is_an_io_error_naming_it() {
    let path = scratch("missing").join("nowhere.osm.pbf");
    let e = read_err(&path);
    assert!(matches!(e, Error::Import(ImportError::Io { .. })), "{e}");
    names_file(&e, &path);
}

#[test]
fn files_that_are_not_pbf_say_what_they_are() {
    let dir = scratch("not-pbf");
    for (name, bytes, needle) in [
        ("empty.osm.pbf", b"".to_vec(), "empty"),
        ("city.osm", b"<?xml version='1.0' encoding='UTF-8'?>\n<osm version=\"0.6\">".to_vec(), "XML"),
        ("notes.osm.pbf", b"These are not the droids you are looking for.".to_vec(), "OSMHeader"),
        ("packed.osm.pbf", vec![0x1f, 0x8b, 8, 0, 0, 0, 0, 0, 0, 3, 1, 2, 3, 4, 5, 6], "gzip"),
        ("tiny.osm.pbf", b"ab".to_vec(), "OSMHeader"),
    ] {
        let path = dir.join(name);
        std::fs::write(&path, bytes).unwrap();
        let e = read_err(&path);
        assert!(matches!(e, Error::NotPbf { .. }), "{name}: {e}");
        names_file(&e, &path);
        assert!(e.to_string().contains(needle), "{name}: '{e}' lacks '{needle}'");
    }
}

#[test]
fn a_truncated_helsinki_is_an_error_naming_the_file_wherever_it_is_cut() {
    let bytes = std::fs::read(helsinki()).unwrap();
    let dir = scratch("truncated");
    let path = dir.join("cut.osm.pbf");
    for cut in [10, 100, 1000, bytes.len() / 3, bytes.len() / 2, bytes.len() - 1000, bytes.len() - 1] {
        std::fs::write(&path, &bytes[..cut]).unwrap();
        let e = read_err(&path);
        assert!(matches!(e, Error::Import(ImportError::Truncated { .. })), "cut at {cut}: {e}");
        names_file(&e, &path);
        assert!(e.to_string().contains("truncated"), "{e}");
    }
    // Stray bytes after the last block are caught too.
    let mut longer = bytes.clone();
    longer.extend_from_slice(&[0, 0]);
    std::fs::write(&path, &longer).unwrap();
    assert!(matches!(read_err(&path), Error::Import(ImportError::Truncated { .. })));
}

#[test]
fn a_corrupt_helsinki_is_an_error_naming_the_file() {
    let bytes = std::fs::read(helsinki()).unwrap();
    let dir = scratch("corrupt");
    let path = dir.join("flipped.osm.pbf");
    // Bytes flipped in the middle of a compressed block: the zlib checksum catches it.
    let mut flipped = bytes.clone();
    let mid = bytes.len() / 2;
    for b in &mut flipped[mid..mid + 16] {
        *b ^= 0xA5;
    }
    std::fs::write(&path, &flipped).unwrap();
    let e = read_err(&path);
    assert!(matches!(e, Error::Corrupt { .. }), "{e}");
    names_file(&e, &path);
    assert!(e.to_string().contains("corrupt") && e.to_string().contains("at byte"), "{e}");

    // Single bytes flipped all over the file, block headers included: an error every
    // time (or, where the byte does not matter, a good read), never a panic.
    let mut errors = 0;
    for k in 0..64 {
        let at = (k * 7919 + 3) % bytes.len();
        let mut one = bytes.clone();
        one[at] ^= 0xFF;
        std::fs::write(&path, &one).unwrap();
        if let Err(e) = pbf::read(&path, &mut no_progress) {
            names_file(&e, &path);
            errors += 1;
        }
    }
    assert!(errors >= 60, "only {errors} of 64 flipped files were refused");
}

#[test]
fn malformed_blocks_that_would_panic_the_decoder_are_errors() {
    let dir = scratch("malformed");
    // A relation member of type 7 (only 0, 1 and 2 exist): osmpbf 0.3 unwraps it.
    let mut out = Vec::new();
    pbf_writer::blob(&mut out, "OSMHeader", &pbf_writer::header_block(&["OsmSchema-V0.6"]));
    let mut block = pbf_writer::Block::new();
    let tags = vec![("type".to_string(), "multipolygon".to_string()), ("building".into(), "yes".into())];
    block.relations(&[(1, vec![(7, 5, "outer".into())], tags)]);
    pbf_writer::blob(&mut out, "OSMData", &block.encode());
    let path = dir.join("member-type.osm.pbf");
    std::fs::write(&path, &out).unwrap();
    let e = read_err(&path);
    assert!(matches!(e, Error::Corrupt { .. }), "{e}");
    names_file(&e, &path);

    // A header that requires a feature this reader lacks.
    let mut out = Vec::new();
    pbf_writer::blob(&mut out, "OSMHeader", &pbf_writer::header_block(&["OsmSchema-V0.6", "HistoricalInformation"]));
    let path = dir.join("history.osm.pbf");
    std::fs::write(&path, &out).unwrap();
    let e = read_err(&path);
    assert!(matches!(e, Error::UnsupportedFeature { .. }) && e.to_string().contains("HistoricalInformation"), "{e}");

    // A block of an unknown type is skipped with a warning.
    let mut s = Synth::new("x");
    s.building(60.17, 24.94, 10.0, 10.0, &[]);
    let mut bytes = s.encode(true);
    pbf_writer::blob(&mut bytes, "Mystery", b"\x01\x02");
    let path = dir.join("mystery.osm.pbf");
    std::fs::write(&path, &bytes).unwrap();
    let data: OsmData = pbf::read(&path, &mut no_progress).unwrap();
    assert!(data.warnings.iter().any(|w| w.contains("'Mystery'")), "{:?}", data.warnings);
}

#[test]
fn an_existing_output_is_kept_unless_forced_and_a_failure_leaves_nothing() {
    let mut s = Synth::new("x");
    s.building(60.17, 24.94, 20.0, 15.0, &[("height", "12")]);
    let dir = scratch("atomic-output");
    let path = dir.join("one.osm.pbf");
    std::fs::write(&path, s.encode(true)).unwrap();
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("mine.txt"), "keep me").unwrap();
    let e = import_file(&path, &out, &ImportOptions::default(), &mut no_progress).unwrap_err();
    assert!(matches!(e, Error::Import(ImportError::OutputExists { .. })) && e.to_string().contains("--force"), "{e}");
    assert_eq!(std::fs::read_to_string(out.join("mine.txt")).unwrap(), "keep me", "nothing was touched");
    // Forced: the folder is replaced whole, and nothing is left beside it.
    import_file(&path, &out, &ImportOptions { force: true, ..Default::default() }, &mut no_progress).unwrap();
    assert!(out.join("scene.toml").exists() && !out.join("mine.txt").exists());
    let beside: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(beside.len(), 2, "only the input and the output: {beside:?}");
    // A failed import (a file cut in half) leaves no output folder, nor a staging one.
    let bytes = std::fs::read(&path).unwrap();
    let cut = dir.join("cut.osm.pbf");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    assert!(import_file(&cut, &dir.join("new"), &ImportOptions::default(), &mut no_progress).is_err());
    let beside: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(beside.len(), 3, "no folder appeared: {beside:?}");
    // A write that fails part way (the target's place is taken by a file) stages and
    // leaves nothing either.
    let blocked = dir.join("blocked");
    std::fs::write(&blocked, "a file").unwrap();
    let city = protrude_osm::build_city(&s.data(), &ImportOptions::default(), &mut no_progress).unwrap();
    assert!(protrude_osm::write_scene(&city, &blocked.join("scene"), false, &mut no_progress).is_err());
    let beside: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(beside.len(), 4, "{beside:?}");
}
