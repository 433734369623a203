//! Determinism (issue #8): the same input, thread count and version give
//! byte-identical JSON, wall times aside, for `solve` (a torus, p = 2),
//! `integrate` and `stability`.

mod common;
use common::squeal;

/// The file with every `"wall_time_s": …` value blanked (the only field
/// that measures the machine rather than the model).
fn text_without_wall_times(path: &std::path::Path) -> String {
    let t = std::fs::read_to_string(path).unwrap();
    t.lines()
        .map(|l| match l.find("\"wall_time_s\":") {
            Some(i) => format!("{}\"wall_time_s\": _", &l[..i]),
            None => l.to_string(),
        })
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn repeated_runs_write_identical_json() {
    let dir = tempfile::tempdir().unwrap();
    let runs: [(&str, Vec<&str>); 3] = [
        (
            "solve",
            vec!["solve", "--example", "two-mode", "--mu", "0.2", "--nh", "3", "-q"],
        ),
        (
            "integrate",
            vec![
                "integrate",
                "--example",
                "hoffmann",
                "--t-end",
                "2",
                "--fixed-end",
                "-q",
            ],
        ),
        (
            "stability",
            vec!["stability", "--example", "two-mode", "--mu", "0:0.3:0.05", "-q"],
        ),
    ];
    for (name, args) in runs {
        let mut texts = Vec::new();
        for k in 0..2 {
            let f = dir.path().join(format!("{name}{k}.json"));
            let a: Vec<&str> = args
                .iter()
                .copied()
                .chain(["--json", f.to_str().unwrap()])
                .collect();
            let (code, text) = squeal(&a);
            assert_eq!(code, 0, "{name}: {text}");
            texts.push(text_without_wall_times(&f));
        }
        assert!(texts[0].len() > 1000, "{name}: a real result");
        assert!(texts[0] == texts[1], "{name}: two runs differ");
    }
}
