//! `squeal map` on the Hoffmann model: the grid's points and files, shards
//! gathered by `--resume` into the whole map, and bad input refused with
//! exit code 2 and nothing written.

mod common;
use common::squeal;

fn read(path: &std::path::Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// A map file without its wall times.
fn strip(mut v: serde_json::Value) -> serde_json::Value {
    let o = v.as_object_mut().unwrap();
    o.remove("wall_time_s");
    o.remove("shard");
    for p in o["points"].as_array_mut().unwrap() {
        p["point"].as_object_mut().unwrap().remove("wall_time_s");
    }
    v
}

const MAP: [&str; 11] = [
    "map",
    "--example",
    "hoffmann",
    "--mu",
    "0.2:0.4:0.1",
    "--parameter",
    "load_scale",
    "--values",
    "0.5,1,2",
    "--nh",
    "5",
];

fn run(out: &std::path::Path, extra: &[&str]) -> (i32, String) {
    squeal(&[&MAP[..], &["--out", out.to_str().unwrap(), "-q"], extra].concat())
}

#[test]
fn the_map_of_the_hoffmann_model_and_its_shards() {
    let dir = tempfile::tempdir().unwrap();
    let whole = dir.path().join("whole");
    let (code, text) = run(&whole, &[]);
    assert_eq!(code, 0, "{text}");
    let m = read(&whole.join("map.json"));
    assert_eq!(m["solved"], 9);
    assert_eq!(m["missing"], 0);
    let pts = m["points"].as_array().unwrap();
    // The Hoffmann model's only mode is unstable from μ ≈ 0.16 on: a cycle at
    // every point, whose contact vibration grows with the load at each μ.
    assert!(pts.iter().all(|p| p["point"]["p"] == 1));
    let peak = |c: usize, i: usize| pts[3 * c + i]["peak_contact_m"].as_f64().unwrap();
    for i in 0..3 {
        assert!(peak(0, i) > 0.0 && peak(0, i) < peak(1, i) && peak(1, i) < peak(2, i));
    }
    for f in ["map.csv", "map.png", "map.svg", "points/002-002.json"] {
        assert!(whole.join(f).exists(), "{f}");
    }
    // Two shards into one folder, gathered by --resume: the whole map.
    let parts = dir.path().join("parts");
    for s in ["1/2", "2/2"] {
        let (code, text) = run(&parts, &["--shard", s]);
        assert_eq!(code, 0, "{text}");
    }
    let shard = read(&parts.join("map.json"));
    assert_eq!(shard["shard"], "2/2");
    assert_eq!(shard["points"].as_array().unwrap().len(), 6);
    let (code, text) = run(&parts, &["--resume"]);
    assert_eq!(code, 0, "{text}");
    assert_eq!(
        strip(read(&parts.join("map.json"))),
        strip(read(&whole.join("map.json")))
    );
}

#[test]
fn bad_maps_are_refused_before_anything_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let cases: [(&[&str], &str); 4] = [
        (&["--values", "1,x"], "--values 1,x: `x` is not a finite number"),
        (&["--parameter", "k9"], "k9"),
        (&["--values", "0,1"], "load scales must be positive"),
        (&["--shard", "4/3"], "--shard 4/3"),
    ];
    for (i, (extra, message)) in cases.iter().enumerate() {
        let out = dir.path().join(format!("bad{i}"));
        let mut args: Vec<&str> = MAP.to_vec();
        for pair in extra.chunks(2) {
            if let Some(at) = args.iter().position(|a| *a == pair[0]) {
                args[at + 1] = pair[1];
            } else {
                args.extend_from_slice(pair);
            }
        }
        let (code, text) = squeal(&[&args[..], &["--out", out.to_str().unwrap(), "-q"]].concat());
        assert_eq!(code, 2, "{extra:?}: {text}");
        assert!(text.contains(message), "{extra:?}: {text}");
        assert!(!out.join("map.json").exists(), "{extra:?}");
    }
}
