//! Helpers shared by the integration tests that run the `squeal` binary.
#![allow(dead_code)]

use std::process::Command;

/// The `squeal` binary under test.
pub fn squeal_cmd() -> Command {
    Command::new(env!("CARGO_BIN_EXE_squeal"))
}

/// Runs `squeal ARGS`: (exit code, stdout + stderr). Fails the test on a panic.
pub fn squeal(args: &[&str]) -> (i32, String) {
    let out = squeal_cmd().args(args).output().unwrap();
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(!text.contains("panicked"), "panic: {text}");
    (out.status.code().unwrap_or(-1), text)
}

/// Runs a command that must succeed; returns stdout + stderr.
pub fn run(cmd: &mut Command) -> String {
    let out = cmd.output().expect("cannot start the command");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.status.success(), "{cmd:?} failed:\n{text}");
    text
}

/// Starts `squeal ARGS` and kills it (SIGKILL) as soon as `marker` exists,
/// or after `timeout`: how the resume tests interrupt a long command.
pub fn kill_when_exists(args: &[String], marker: &std::path::Path, timeout: std::time::Duration) {
    let mut child = squeal_cmd()
        .args(args)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let t0 = std::time::Instant::now();
    while !marker.exists() && t0.elapsed() < timeout {
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
}

/// Asserts that two results' `frequencies_hz` have the same length and agree
/// to `rel` relative: |a − b| < rel·a for each fundamental.
pub fn assert_frequencies_close(a: &serde_json::Value, b: &serde_json::Value, rel: f64, what: &str) {
    let (fa, fb) = (
        a["frequencies_hz"].as_array().unwrap(),
        b["frequencies_hz"].as_array().unwrap(),
    );
    assert_eq!(fa.len(), fb.len(), "{what}: {fa:?} vs {fb:?}");
    for (x, y) in fa.iter().zip(fb) {
        let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
        assert!((x - y).abs() < rel * x, "{what}: {x} vs {y}");
    }
}

/// Asserts that two JSON values have the same structure, the same strings,
/// booleans and integers, and floats equal to 1e-9 relative: the same
/// numbers, up to the last digits that the CPU's vector kernels may round
/// differently.
pub fn assert_same_numbers(a: &serde_json::Value, b: &serde_json::Value, at: &str) {
    use serde_json::Value;
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            let (mut kx, mut ky): (Vec<&String>, Vec<&String>) = (x.keys().collect(), y.keys().collect());
            kx.sort();
            ky.sort();
            assert_eq!(kx, ky, "{at}: keys differ");
            for k in kx {
                assert_same_numbers(&x[k], &y[k], &format!("{at}.{k}"));
            }
        }
        (Value::Array(x), Value::Array(y)) => {
            assert_eq!(x.len(), y.len(), "{at}: lengths differ");
            for (i, (u, v)) in x.iter().zip(y).enumerate() {
                assert_same_numbers(u, v, &format!("{at}[{i}]"));
            }
        }
        (Value::Number(x), Value::Number(y)) if x.is_f64() || y.is_f64() => {
            let (u, v) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            assert!((u - v).abs() <= 1e-9 * u.abs().max(v.abs()), "{at}: {u} vs {v}");
        }
        _ => assert_eq!(a, b, "{at}"),
    }
}
