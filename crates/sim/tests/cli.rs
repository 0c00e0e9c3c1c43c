//! The `pingpong-sim` binary: argument validation (typed errors, clear messages, non-zero
//! exit, never a panic) and a small run of each command.

use std::path::PathBuf;
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_pingpong-sim"))
}

fn states() -> String {
    concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../data/deepmind/rallies-1000.json"
    )
    .to_string()
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("pingpong-sim-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir.join(name)
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().expect("the binary runs")
}

/// Fails with a non-zero code, no panic, and a message containing `needle`.
fn refused(args: &[&str], needle: &str) {
    let out = run(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{args:?} succeeded");
    assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    assert!(
        err.contains(needle),
        "{args:?}: expected {needle:?} in the message, got: {err}"
    );
}

#[test]
fn invalid_arguments_are_refused_with_a_message() {
    let out = tmp("out.json");
    let out = out.to_str().expect("utf-8 path");
    let s = states();
    refused(
        &[
            "trials",
            "--states",
            "/nonexistent/states.json",
            "--json",
            out,
        ],
        "cannot read the states",
    );
    let bad = tmp("bad.json");
    std::fs::write(&bad, "{ not json").expect("write");
    let bad = bad.to_str().expect("utf-8 path");
    refused(
        &["trials", "--states", bad, "--json", out],
        "not a ball-state file",
    );
    let empty = tmp("empty.json");
    std::fs::write(&empty, "[]").expect("write");
    refused(
        &[
            "trials",
            "--states",
            empty.to_str().expect("utf-8"),
            "--json",
            out,
        ],
        "no state",
    );
    refused(
        &["trials", "--states", &s, "--limit", "0", "--json", out],
        "--limit",
    );
    refused(
        &["trials", "--states", &s, "--noise-mm", "-1", "--json", out],
        "noise",
    );
    refused(
        &["trials", "--states", &s, "--noise-mm", "nan", "--json", out],
        "finite",
    );
    refused(
        &["trials", "--states", &s, "--drop", "1.5", "--json", out],
        "probability must be in [0, 1]",
    );
    for (flag, value, needle) in [
        ("--latency-ms", "-1", "latency must be in [0, 1000] ms"),
        ("--latency-ms", "inf", "finite"),
        ("--jitter-ms", "11", "jitter σ must be in [0, 10] ms"),
        (
            "--pixel-noise",
            "-0.5",
            "pixel noise σ must be in [0, 50] px",
        ),
        ("--pixel-noise", "x", "not a number"),
        ("--vision", "mono", "invalid value 'mono'"),
    ] {
        refused(
            &["trials", "--states", &s, flag, value, "--json", out],
            needle,
        );
    }
    refused(
        &[
            "trials",
            "--states",
            &s,
            "--outliers",
            "-0.1",
            "--json",
            out,
        ],
        "probability must be in [0, 1]",
    );
    refused(
        &[
            "trials",
            "--states",
            &s,
            "--strategy",
            "random",
            "--json",
            out,
        ],
        "invalid value 'random'",
    );
    refused(&["trials", "--states", &s], "--json");
    refused(&["trials", "--json", out], "--states");
    refused(
        &[
            "trials",
            "--states",
            &s,
            "--json",
            "/proc/forbidden/out.json",
        ],
        "its directory does not exist",
    );
    refused(
        &["rally", "--seed", "1", "--max-strokes", "0"],
        "--max-strokes",
    );
    refused(&["rally", "--seed", "-3", "--max-strokes", "2"], "--seed");
    refused(&["fly"], "unrecognized subcommand");
}

#[test]
fn trials_write_a_summary_and_records() {
    let out = tmp("summary.json");
    let o = run(&[
        "trials",
        "--states",
        &states(),
        "--limit",
        "3",
        "--strategy",
        "fuzzy,fixed-height",
        "--seed",
        "4",
        "--noise-mm",
        "1.5",
        "--drop",
        "0.02",
        "--outliers",
        "0",
        "--threads",
        "2",
        "--json",
        out.to_str().expect("utf-8"),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&out).expect("summary written");
    let v: serde_json::Value = serde_json::from_str(&text).expect("JSON");
    for key in [
        "trials",
        "reachable",
        "returned",
        "return_rate",
        "return_rate_reachable",
        "median_landing_error_m",
        "median_strike_error_m",
        "misses",
        "limit_violations",
        "wall_time_s",
        "realtime_factor",
    ] {
        assert!(v.get(key).is_some(), "summary lacks {key}");
    }
    assert_eq!(v["trials"], 3);
    assert_eq!(v["strategy"], "fuzzy");
    assert_eq!(v["others"][0]["strategy"], "fixed-height");
    let records = std::fs::read_to_string(out.with_extension("trials.jsonl")).expect("records");
    let lines: Vec<serde_json::Value> = records
        .lines()
        .map(|l| serde_json::from_str(l).expect("a JSON record per line"))
        .collect();
    assert_eq!(lines.len(), 6);
    assert!(lines.iter().all(|r| r["limit_violations"] == 0));
}

/// The camera options reach the world: the stereo model loses frames out of its views (the
/// returned ball flies off the images), the isotropic one never does; a longer latency
/// changes the trials.
#[test]
fn the_camera_options_reach_the_world() {
    let records = |extra: &[&str], name: &str| -> Vec<serde_json::Value> {
        let out = tmp(name);
        let s = states();
        let mut args = vec![
            "trials",
            "--states",
            &s,
            "--limit",
            "3",
            "--threads",
            "1",
            "--json",
        ];
        let o = out.to_str().expect("utf-8").to_string();
        args.push(&o);
        args.extend_from_slice(extra);
        let r = run(&args);
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        std::fs::read_to_string(out.with_extension("trials.jsonl"))
            .expect("records")
            .lines()
            .map(|l| serde_json::from_str(l).expect("JSON"))
            .collect()
    };
    let sum = |rs: &[serde_json::Value], k: &str| -> u64 {
        rs.iter()
            .map(|r| r["vision"][k].as_u64().expect("a counter"))
            .sum()
    };
    let iso = records(&[], "cam-iso.json");
    let st = records(
        &[
            "--vision",
            "stereo",
            "--pixel-noise",
            "0.3",
            "--jitter-ms",
            "2",
        ],
        "cam-stereo.json",
    );
    assert_eq!(sum(&iso, "out_of_view") + sum(&iso, "occluded"), 0);
    assert!(sum(&st, "out_of_view") + sum(&st, "occluded") > 0);
    let late = records(&["--latency-ms", "60"], "cam-late.json");
    let strikes = |rs: &[serde_json::Value]| -> Vec<serde_json::Value> {
        rs.iter().map(|r| r["strike"].clone()).collect()
    };
    assert_ne!(strikes(&late), strikes(&iso));
    assert_eq!(strikes(&records(&[], "cam-iso2.json")), strikes(&iso));
}

#[test]
fn rally_runs() {
    let out = tmp("rally.json");
    let o = run(&[
        "rally",
        "--seed",
        "6",
        "--max-strokes",
        "2",
        "--json",
        out.to_str().expect("utf-8"),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("legal returns"), "{stdout}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).expect("written")).expect("JSON");
    assert_eq!(v["limit_violations"], 0);
}

fn example_config() -> String {
    concat!(env!("CARGO_MANIFEST_DIR"), "/../../config/default.toml").to_string()
}

/// Runs `trials` on 3 states and returns the summary JSON.
fn trials_summary(extra: &[&str], name: &str) -> serde_json::Value {
    let out = tmp(name);
    let s = states();
    let mut args = vec![
        "trials",
        "--states",
        &s,
        "--limit",
        "3",
        "--threads",
        "1",
        "--json",
        out.to_str().expect("utf-8"),
    ];
    args.extend_from_slice(extra);
    let o = run(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_str(&std::fs::read_to_string(&out).expect("written")).expect("JSON")
}

#[test]
fn the_config_file_is_read_and_the_command_line_wins() {
    let cfg = tmp("run.toml");
    std::fs::write(
        &cfg,
        "[sim]\nseed = 4\n[vision]\nnoise_mm = 1.0\n[strategy]\nname = \"fixed-height\"\nheight_m = 0.3\n",
    )
    .expect("write");
    let cfg = cfg.to_str().expect("utf-8");
    // The file's seed and strategy are used (the global option goes before or after the command).
    let v = trials_summary(&["--config", cfg], "cfg-a.json");
    assert_eq!(
        (v["seed"].as_u64(), v["strategy"].as_str()),
        (Some(4), Some("fixed-height"))
    );
    let out = tmp("cfg-b.json");
    let o = run(&[
        "--config",
        cfg,
        "trials",
        "--states",
        &states(),
        "--limit",
        "3",
        "--threads",
        "1",
        "--json",
        out.to_str().expect("utf-8"),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let w: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).expect("written")).expect("JSON");
    assert_eq!(w["seed"], 4);
    // Options on the command line win over the file.
    let v = trials_summary(
        &["--config", cfg, "--seed", "5", "--strategy", "fuzzy"],
        "cfg-c.json",
    );
    assert_eq!(
        (v["seed"].as_u64(), v["strategy"].as_str()),
        (Some(5), Some("fuzzy"))
    );
    // The example file is the defaults: the same run as without a file.
    let with = trials_summary(&["--config", &example_config()], "cfg-d.json");
    let without = trials_summary(&[], "cfg-e.json");
    for key in [
        "strategy",
        "seed",
        "in_play",
        "reachable",
        "returned",
        "misses",
    ] {
        assert_eq!(with[key], without[key], "{key}");
    }
}

#[test]
fn bad_config_files_are_refused_naming_the_key() {
    let out = tmp("cfg-bad.json");
    let out = out.to_str().expect("utf-8");
    let s = states();
    for (i, (text, needle)) in [
        ("[sim]\nnosie_mm = 1\n", "unknown key sim.nosie_mm"),
        (
            "[vision]\nnoise_mm = 'a'\n",
            "vision.noise_mm must be a number",
        ),
        ("[sim]\nnoise_mm = 1\n", "unknown key sim.noise_mm"),
        (
            "[vision]\nmodel = 'mono'\n",
            "vision.model must be one of isotropic, stereo",
        ),
        (
            "[estimator]\ninit_frames = 2\n",
            "estimator.init_frames is refused",
        ),
        (
            "[[vision.cameras]]\nfocal_px = 1\n[[vision.cameras]]\n",
            "vision.cameras[0].focal_px is refused",
        ),
        ("[sim]\nseed = 1.5\n", "sim.seed must be an integer"),
        ("[strategy]\nname = 'lob'\n", "strategy.name must be one of"),
        (
            "[vision]\ndrop = 1.5\n",
            "vision.drop must be in [0, 1], got 1.5",
        ),
        (
            "[randomise]\nscale = 11\n",
            "randomise.scale must be in [0, 10], got 11",
        ),
        (
            "[strategy]\nheight_m = nan\n",
            "strategy.height_m must be in",
        ),
        ("[sim\n", "invalid TOML (line 1"),
    ]
    .into_iter()
    .enumerate()
    {
        let cfg = tmp(&format!("bad-{i}.toml"));
        std::fs::write(&cfg, text).expect("write");
        let cfg = cfg.to_str().expect("utf-8");
        let args = ["trials", "--states", &s, "--config", cfg, "--json", out];
        refused(&args, needle);
        assert_eq!(run(&args).status.code(), Some(2), "{text:?}");
        refused(&["rally", "--max-strokes", "1", "--config", cfg], needle);
    }
    refused(
        &[
            "rally",
            "--max-strokes",
            "1",
            "--config",
            "/nonexistent/run.toml",
        ],
        "cannot read it",
    );
}

/// Issue 15, data loss: an output that is an input, a device, a directory or nowhere is
/// refused before any work, and the input is left as it was.
#[test]
fn outputs_never_overwrite_inputs_or_land_on_devices() {
    let input = tmp("own-input.json");
    std::fs::copy(states(), &input).expect("copy");
    let before = std::fs::read(&input).expect("read");
    let i = input.to_str().expect("utf-8");
    let dot = input
        .parent()
        .expect("dir")
        .join(".")
        .join("own-input.json");
    let cfg = tmp("own-config.toml");
    std::fs::write(&cfg, "").expect("write");
    let c = cfg.to_str().expect("utf-8");
    // The records go to X.trials.jsonl: an input of that name is refused too.
    let rec_input = tmp("rec.trials.jsonl");
    std::fs::copy(states(), &rec_input).expect("copy");
    let rec_json = tmp("rec.json");
    let dir = tmp("");
    for (args, needle) in [
        (
            vec!["trials", "--states", i, "--json", i],
            "would overwrite the input",
        ),
        (
            vec![
                "trials",
                "--states",
                i,
                "--json",
                dot.to_str().expect("utf-8"),
            ],
            "would overwrite the input",
        ),
        (
            vec![
                "--config",
                c,
                "trials",
                "--states",
                &states(),
                "--limit",
                "1",
                "--json",
                c,
            ],
            "would overwrite the input",
        ),
        (
            vec![
                "trials",
                "--states",
                rec_input.to_str().expect("utf-8"),
                "--json",
                rec_json.to_str().expect("utf-8"),
            ],
            "would overwrite the input",
        ),
        (
            vec!["--config", c, "rally", "--max-strokes", "1", "--json", c],
            "would overwrite the input",
        ),
        (
            vec!["trials", "--states", i, "--json", "/dev/null"],
            "not a regular file",
        ),
        (
            vec![
                "trials",
                "--states",
                i,
                "--json",
                dir.to_str().expect("utf-8"),
            ],
            "not a regular file",
        ),
        (
            vec!["trials", "--states", i, "--json", "/no/such/dir/out.json"],
            "its directory does not exist",
        ),
        (
            vec!["trials", "--states", "/dev/zero", "--json", "/tmp/x.json"],
            "not a regular file",
        ),
        (
            vec!["--config", "/dev/zero", "rally", "--max-strokes", "1"],
            "not a regular file",
        ),
    ] {
        refused(&args, needle);
    }
    assert_eq!(std::fs::read(&input).expect("read"), before);
    assert_eq!(std::fs::read_to_string(&cfg).expect("read"), "");
    assert!(!std::path::Path::new("/dev/null.trials.jsonl").exists());
    assert!(!rec_json.exists());
}

/// Issue 15: a failed print is an error with a message and exit status 1, not a panic.
#[test]
fn a_full_stdout_is_an_error_not_a_panic() {
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .expect("/dev/full");
    let out = bin()
        .args(["rally", "--max-strokes", "1"])
        .stdout(full)
        .output()
        .expect("the binary runs");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("cannot write <stdout>") && !err.contains("panicked"),
        "{err}"
    );
}

/// Issue 15: Ctrl-C ends a run at once with one line and 130, leaving neither the outputs
/// nor their temporary files.
#[test]
fn ctrl_c_leaves_no_output_and_no_temporary() {
    let dir = tmp("sigint");
    std::fs::create_dir_all(&dir).expect("dir");
    let out = dir.join("o.json");
    let child = bin()
        .args(["trials", "--states", &states(), "--json"])
        .arg(&out)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("spawn");
    // Started and running (1000 trials take tens of seconds on this machine).
    std::thread::sleep(std::time::Duration::from_secs(3));
    let status = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("kill");
    assert!(status.success());
    let o = child.wait_with_output().expect("wait");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(130), "{err}");
    assert!(
        err.contains("interrupted") && !err.contains("panicked"),
        "{err}"
    );
    let left: Vec<_> = std::fs::read_dir(&dir)
        .expect("dir")
        .map(|e| e.expect("entry").file_name())
        .collect();
    assert!(left.is_empty(), "left behind: {left:?}");
}
