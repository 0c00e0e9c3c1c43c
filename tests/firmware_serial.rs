//! Issue 17: the serial-mode firmware under QEMU in the closed loop, against its f32 twin
//! in this process (the same `pingpong_wire::Device` code): 10 real rally states, the same
//! verdicts; a QEMU that dies and one that never answers are failed trials with the
//! reason. Needs `qemu-system-arm` and the thumbv7em target, which `make test` installs; it
//! runs them explicitly (`-- --include-ignored`).

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

use pingpong::sim::RunConfig;
use pingpong::sim::remote::{ControllerChoice, QemuOptions, RemoteError};
use pingpong::sim::states::load_states;
use pingpong::sim::trial::{Incoming, TrialError, TrialSetup, run_trial_on, run_trials_on};

fn firmware(name: &str) -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let target = root.join("target");
    let build = Command::new(env!("CARGO"))
        .args(["build", "--release", "--target-dir"])
        .arg(&target)
        .current_dir(root.join("crates/firmware"))
        .status()
        .expect("run cargo");
    assert!(build.success(), "firmware build failed");
    target.join("thumbv7em-none-eabihf/release").join(name)
}

fn setup() -> TrialSetup {
    let c = RunConfig::default();
    TrialSetup::new(c.sim_config(), c.controller_config()).expect("fits")
}

#[test]
#[ignore = "needs qemu-system-arm and the thumbv7em-none-eabihf target: run by `make test`"]
fn the_firmware_under_qemu_plays_the_trials_of_its_twin() {
    let states = load_states(Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/data/deepmind/rallies-1000.json"
    )))
    .expect("states");
    let incoming: Vec<Incoming> = states.into_iter().take(10).map(Incoming::Real).collect();
    let s = setup();
    let qemu = ControllerChoice::Qemu(QemuOptions::new(firmware("pingpong-firmware-serial")));
    let twin = run_trials_on(&s, 0, 0, &incoming, &ControllerChoice::F32, &|_| {});
    // Five emulators at a time: a lock-step trial waits on the UART far more than it
    // computes (docs/wire.md).
    let fw: Vec<_> = std::thread::scope(|sc| {
        let runs: Vec<_> = incoming
            .chunks(2)
            .enumerate()
            .map(|(k, c)| {
                let (s, qemu) = (&s, &qemu);
                sc.spawn(move || run_trials_on(s, 0, 2 * k as u64, c, qemu, &|_| {}))
            })
            .collect();
        runs.into_iter()
            .flat_map(|h| h.join().expect("a trial thread"))
            .collect()
    });
    let mut legal = 0;
    for (i, (a, b)) in twin.iter().zip(fw.iter()).enumerate() {
        let (a, b) = (a.as_ref().expect("twin"), b.as_ref().expect("qemu"));
        assert_eq!(a.verdict, b.verdict, "trial {i}");
        assert_eq!(a.controller.plans, b.controller.plans, "trial {i}");
        assert_eq!(b.limit_violations, 0);
        legal += usize::from(b.legal);
    }
    assert!(legal >= 7, "{legal} legal returns of 10");
}

#[test]
#[ignore = "needs qemu-system-arm and the thumbv7em-none-eabihf target: run by `make test`"]
fn a_qemu_that_dies_or_hangs_is_a_failed_trial_with_its_reason() {
    let s = setup();
    let run = |qemu: &str, elf: PathBuf| {
        let mut o = QemuOptions::new(elf);
        o.qemu = PathBuf::from(qemu);
        o.timeout = Duration::from_secs(2);
        run_trial_on(&s, 0, 0, &Incoming::Launcher, &ControllerChoice::Qemu(o))
    };
    let serial = firmware("pingpong-firmware-serial");
    // An emulator that exits at once (`false` in its place).
    let r = run("false", serial);
    assert!(
        matches!(&r, Err(TrialError::Remote(RemoteError::Died(e))) if e.contains("qemu exited")),
        "{r:?}"
    );
    // The replay image never answers on the UART (its semihosting call faults without
    // -semihosting and the core stops in the fault handler): a timeout.
    let r = run("qemu-system-arm", firmware("pingpong-firmware"));
    assert!(
        matches!(&r, Err(TrialError::Remote(RemoteError::Hung(_)))),
        "{r:?}"
    );
}
