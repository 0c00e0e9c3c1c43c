//! Issue 7: the firmware image's replay (QEMU, Cortex-M4F, f32) against the same replay on
//! the host (f32). The QEMU comparison needs `qemu-system-arm` and the thumbv7em target,
//! which `make test` installs; it is run there explicitly (`-- --ignored`).

use std::path::Path;
use std::process::Command;

use pingpong::core::control::ControllerConfig;
use pingpong::core::control::replay::replay;

const FRAMES: &[u8] = include_bytes!("../crates/firmware/frames.bin");

fn host_replay() -> String {
    let mut out = String::new();
    let s = replay(ControllerConfig::<f32>::default(), FRAMES, 1000, &mut out).expect("replay");
    out.push_str(&format!(
        "done frames={} ticks={} plans={} hits={}\n",
        s.frames, s.ticks, s.plans, s.hits
    ));
    out
}

/// Lines agree: the same tick, phase, plan id and event; axis positions within `tol`.
fn compare(a: &str, b: &str, tol: f64) {
    let (la, lb): (Vec<_>, Vec<_>) = (a.lines().collect(), b.lines().collect());
    assert_eq!(la.len(), lb.len(), "line counts differ");
    for (x, y) in la.iter().zip(lb.iter()) {
        let (tx, ty): (Vec<_>, Vec<_>) = (x.split(' ').collect(), y.split(' ').collect());
        assert_eq!(tx.len(), ty.len(), "{x} | {y}");
        for (u, v) in tx.iter().zip(ty.iter()) {
            match (u.parse::<f64>(), v.parse::<f64>()) {
                (Ok(p), Ok(q)) if u.contains('.') => assert!((p - q).abs() <= tol, "{x} | {y}"),
                _ => assert_eq!(u, v, "{x} | {y}"),
            }
        }
    }
}

#[test]
fn host_replay_strikes_once_and_goes_home() {
    let out = host_replay();
    let last = out.lines().last().expect("lines");
    assert!(last.contains("hits=1"), "{last}");
    assert!(out.lines().any(|l| l.contains(" home ")));
    // The same replay in f64 takes the same decisions.
    let mut o64 = String::new();
    replay(ControllerConfig::<f64>::default(), FRAMES, 1000, &mut o64).expect("replay");
    let events = |s: &str| -> Vec<String> {
        s.lines()
            .filter_map(|l| {
                let t: Vec<_> = l.split(' ').collect();
                (t.len() > 8 && t[3] != "-" && t[3] != "planned")
                    .then(|| format!("{} {}", t[1], t[3]))
            })
            .collect()
    };
    assert_eq!(events(&out), events(&o64));
}

#[test]
#[ignore = "needs qemu-system-arm and the thumbv7em-none-eabihf target: run by `make test`"]
fn firmware_under_qemu_matches_the_host() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let fw = root.join("crates/firmware");
    let target = root.join("target");
    let build = Command::new(env!("CARGO"))
        .args(["build", "--release", "--target-dir"])
        .arg(&target)
        .current_dir(&fw)
        .status()
        .expect("run cargo");
    assert!(build.success(), "firmware build failed");
    let elf = target.join("thumbv7em-none-eabihf/release/pingpong-firmware");
    // -icount shift=0: 1 ns of virtual time per instruction, which the firmware's tick
    // meter reads with SysTick (crates/firmware/src/measure.rs).
    let run = Command::new("qemu-system-arm")
        .args(["-M", "mps2-an386", "-cpu", "cortex-m4", "-nographic"])
        .args(["-icount", "shift=0"])
        .args(["-semihosting-config", "enable=on,target=native", "-kernel"])
        .arg(&elf)
        .output()
        .expect("run qemu-system-arm");
    assert!(
        run.status.success(),
        "firmware exit status {:?}",
        run.status
    );
    let qemu = String::from_utf8(run.stdout).expect("utf-8");
    // The measurement lines follow the replay's; the rest is compared with the host.
    let (replayed, measured) = qemu
        .split_once("\nstack high-water: ")
        .expect("a stack high-water line after the replay");
    compare(&format!("{replayed}\n"), &host_replay(), 2e-6);
    let measured: Vec<&str> = measured.lines().collect();
    let [stack, ram, ticks] = measured[..] else {
        panic!("three measurement lines: {measured:?}");
    };
    let bytes = |s: &str| -> u64 {
        s.strip_suffix(" B")
            .and_then(|n| n.parse().ok())
            .unwrap_or_else(|| panic!("`N B`: {s}"))
    };
    // Stack and static RAM guards (docs/firmware.md: the stack's goal, 16 KiB, is not met
    // yet; static RAM holds the controller and the meter).
    let stack = bytes(stack);
    assert!(
        stack > 1024 && stack <= STACK_GUARD_B,
        "stack high-water {stack} B"
    );
    let ram = bytes(ram.strip_prefix("static RAM: ").expect("static RAM line"));
    assert!(ram <= 16 * 1024, "static RAM {ram} B");
    // `tick instructions: frame p50 A p99 B max C; idle p50 D max E`, ordered.
    let n: Vec<u64> = ticks
        .strip_prefix("tick instructions: frame p50 ")
        .map(|r| {
            r.replace(" p99 ", " ")
                .replace(" max ", " ")
                .replace("; idle p50 ", " ")
        })
        .expect("tick instructions line")
        .split(' ')
        .map(|x| x.parse().expect("a count"))
        .collect();
    let [f50, f99, fmax, i50, imax] = n[..] else {
        panic!("five counts: {ticks}");
    };
    assert!(0 < f50 && f50 <= f99 && f99 <= fmax, "{ticks}");
    assert!(0 < i50 && i50 <= imax && i50 < f50, "{ticks}");
}

/// The firmware's stack high-water guard, bytes: above today's 20,868 B (the goal, 16 KiB,
/// is not met: the controller's selection frame, docs/firmware.md).
const STACK_GUARD_B: u64 = 24 * 1024;
