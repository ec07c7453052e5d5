//! tmp
use protrude_osm::pbf;
use std::collections::BTreeMap;
fn main() {
    let d = pbf::read(std::path::Path::new("data/helsinki.osm.pbf"), &mut |_| {}).unwrap();
    let mut c: BTreeMap<String, usize> = BTreeMap::new();
    let ways: std::collections::HashMap<i64, &protrude_osm::model::Way> = d.ways.iter().map(|w| (w.id, w)).collect();
    let cat = |t: &protrude_osm::model::Tags| {
        if t.get("height").is_some() || t.get("building:height").is_some() {
            "H"
        } else if t.get("building:levels").is_some() {
            "L"
        } else {
            "N"
        }
    };
    for w in &d.ways {
        let b = w.tags.get("building").is_some();
        let p = w.tags.get("building:part").is_some();
        if b || p {
            let complete = w.nodes.iter().all(|n| d.nodes.contains_key(n));
            *c.entry(format!("way b={b} p={p} complete={complete} {}", cat(&w.tags))).or_default() += 1;
        }
    }
    for r in &d.relations {
        let b = r.tags.get("building").is_some();
        let complete =
            r.members.iter().all(|m| ways.get(&m.id).is_some_and(|w| w.nodes.iter().all(|n| d.nodes.contains_key(n))));
        *c.entry(format!("rel b={b} complete={complete} {}", cat(&r.tags))).or_default() += 1;
    }
    for (k, v) in c {
        println!("{v:6} {k}");
    }
}
