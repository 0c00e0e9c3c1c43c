//! `pingpong-sim`: trials and rallies of the robot's controller in the closed-loop world
//! (`docs/simulator.md`, "Trials").
//!
//! ```text
//! pingpong-sim trials --states FILE [--limit N] [--strategy fuzzy|margin|fixed-height|virtual-plane|all[,…]]
//!                     [--seed S] [--vision isotropic|stereo] [--noise-mm σ] [--pixel-noise PX]
//!                     [--latency-ms L] [--jitter-ms J] [--drop P] [--outliers P] [--threads N]
//!                     --json OUT
//! pingpong-sim trials --launcher --limit N … --json OUT
//! pingpong-sim trials --tracks FILE [--fit-table] [--limit N] … --json OUT
//! pingpong-sim trials --states FILE … --controller f64|f32|qemu [--firmware ELF] --json OUT
//! pingpong-sim rally --seed S --max-strokes N [--strategy …] [--json OUT]
//! pingpong-sim derive-region --states FILE [--first N]
//! pingpong-sim --config FILE.toml trials|rally …
//! ```
//!
//! `--config FILE.toml` (before or after the command) reads the run configuration shared
//! with the Python package (`pingpong_sim::run_config`, `docs/config.md`): `[sim]` seed,
//! `[vision]` (camera model, rate, latency, jitter, noise, drops, outliers, cameras),
//! `[estimator]`, `[randomise]` and `[strategy]` (`[demo]` is the Python demo's). Options
//! given on the command line win over the file; a bad file exits with status 2 and a
//! message naming the key.
//!
//! `trials` writes the summary of the first strategy to OUT (JSON), the summaries of any
//! further strategies under its `"others"` key, and every trial's record as one JSON line to
//! OUT with its extension replaced by `.trials.jsonl`. Every argument is validated; an
//! invalid one exits with a message and a non-zero code.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use clap::{Args, Parser, Subcommand, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};

use pingpong_core::strike::Strategy;
use pingpong_sim::config::VisionModel;
use pingpong_sim::files::{AtomicFile, FileError, check_outputs, read_input};
use pingpong_sim::remote::{ControllerChoice, QemuOptions};
use pingpong_sim::replay::{Replay, load_replays, run_replay_trials};
use pingpong_sim::run_config::{
    HEIGHT_M_RANGE, JITTER_MS_RANGE, LATENCY_MS_RANGE, NOISE_MM_RANGE, PIXEL_NOISE_PX_RANGE,
    PLANE_Y_M_RANGE, PROBABILITY_RANGE, RunConfig, RunConfigError, StrategyName,
};
use pingpong_sim::states::load_states;
use pingpong_sim::trial::{
    Incoming, TrialError, TrialRecord, TrialSetup, run_rally, run_trials_on, summarise,
};

#[derive(Parser, Debug)]
#[command(
    name = "pingpong-sim",
    version,
    about = "Trials and rallies of the pingpong robot in the closed-loop simulator"
)]
struct Cli {
    /// Run configuration (TOML, docs/config.md); options given on the command line win.
    #[arg(long, global = true, value_name = "FILE.toml")]
    config: Option<PathBuf>,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Runs one trial per incoming ball and writes a summary and the per-trial records.
    Trials(TrialsArgs),
    /// A rally: robot against the world's opponent, from a launched ball.
    Rally(RallyArgs),
    /// Derives stage 1's optimal region and the margin strategy's scales from the training
    /// rally states (`docs/strike.md`, "The derived region", "The margin strategy") and
    /// prints them.
    DeriveRegion(DeriveArgs),
    /// Passes wire frames from a vision system on UDP to a microcontroller on a serial line,
    /// and its replies back (docs/wire.md, "The bridge"); until Ctrl-C.
    Bridge(BridgeArgs),
}

#[derive(Args, Debug)]
struct BridgeArgs {
    /// The UDP address to listen on for the vision system's frames (e.g. 0.0.0.0:5005).
    #[arg(long, value_name = "ADDR")]
    udp: std::net::SocketAddr,
    /// The serial device of the microcontroller (e.g. /dev/ttyACM0).
    #[arg(long, value_name = "DEV")]
    serial: PathBuf,
    /// Where the microcontroller's replies go (default: the address of the last datagram
    /// with an accepted frame).
    #[arg(long = "reply-to", value_name = "ADDR")]
    reply_to: Option<std::net::SocketAddr>,
    /// The serial line's speed, baud.
    #[arg(long, default_value_t = 115_200, value_parser = parse_baud)]
    baud: u32,
}

fn parse_baud(s: &str) -> Result<u32, String> {
    let b: u32 = s.parse().map_err(|e| format!("{e}"))?;
    if pingpong_sim::bridge::BAUDS.contains(&b) {
        Ok(b)
    } else {
        Err(format!("one of {:?}", pingpong_sim::bridge::BAUDS))
    }
}

/// Set by Ctrl-C while a bridge runs: it stops and prints its counters.
static BRIDGE_STOP: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);
/// A bridge runs (Ctrl-C stops it instead of exiting at once).
static BRIDGING: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

fn bridge(a: &BridgeArgs) -> Result<(), CliError> {
    use std::sync::atomic::Ordering;
    let b = pingpong_sim::bridge::Bridge::open(a.udp, &a.serial, a.baud, a.reply_to)
        .map_err(CliError::Bridge)?;
    let at = b.local_addr().map_err(CliError::Bridge)?;
    eprintln!(
        "bridge: UDP {at} <-> serial {} at {} baud; replies to {}",
        a.serial.display(),
        a.baud,
        a.reply_to
            .map_or("the last sender".to_string(), |r| r.to_string())
    );
    BRIDGING.store(true, Ordering::SeqCst);
    let s = b
        .run(&BRIDGE_STOP, &|line: &str| eprintln!("{line}"))
        .map_err(CliError::Bridge)?;
    let c = |c: &pingpong_wire::Counters| {
        format!(
            "{} accepted, {} refused (bad CRC {}, too long {}, bad version {}, unknown kind {}, \
             truncated {}, malformed {}, config {}, protocol {})",
            c.accepted,
            c.refused(),
            c.bad_crc,
            c.too_long,
            c.bad_version,
            c.unknown_kind,
            c.truncated,
            c.malformed,
            c.config,
            c.protocol
        )
    };
    eprintln!(
        "bridge: {} datagrams; UDP frames {}; serial frames {}; {} frames to the MCU, {} \
         datagrams to the peer, {} unrouted",
        s.datagrams,
        c(&s.udp),
        c(&s.serial),
        s.to_serial,
        s.to_udp,
        s.unrouted
    );
    // Stopped by Ctrl-C: the shell's 130, as the other commands.
    std::process::exit(130)
}

#[derive(Args, Debug)]
struct DeriveArgs {
    /// Real ball states (DeepMind's JSON format).
    #[arg(long, value_name = "FILE")]
    states: PathBuf,
    /// Use the first N states (the training split; default 500, the first half of
    /// rallies-1000.json).
    #[arg(long, value_name = "N", default_value_t = pingpong_sim::region::TRAINING_STATES as u64,
          value_parser = clap::value_parser!(u64).range(4..))]
    first: u64,
}

#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
enum StrategyArg {
    /// Su's two-stage fuzzy decision.
    Fuzzy,
    /// The candidate with the largest robustness margin (ours).
    Margin,
    /// The first rising crossing of a fixed height after the bounce.
    FixedHeight,
    /// The crossing of a vertical plane Y_M = const after the bounce.
    VirtualPlane,
    /// Every strategy above (trials only).
    All,
}

impl StrategyArg {
    /// The strategies this argument names.
    fn names(self) -> &'static [StrategyName] {
        match self {
            StrategyArg::Fuzzy => &[StrategyName::Fuzzy],
            StrategyArg::Margin => &[StrategyName::Margin],
            StrategyArg::FixedHeight => &[StrategyName::FixedHeight],
            StrategyArg::VirtualPlane => &[StrategyName::VirtualPlane],
            StrategyArg::All => &StrategyName::ALL,
        }
    }
}

#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
enum VisionArg {
    /// Gaussian noise of σ per axis of frame T (--noise-mm).
    Isotropic,
    /// The stereo cameras of [vision] (--pixel-noise), triangulated.
    Stereo,
}

#[derive(Args, Debug, Clone)]
struct WorldArgs {
    /// Camera model (default: [vision] model, isotropic).
    #[arg(long, value_enum)]
    vision: Option<VisionArg>,
    /// Isotropic camera noise σ per axis, mm (default: [vision] noise_mm, the world's 2 mm).
    #[arg(long = "noise-mm", value_name = "σ", allow_negative_numbers = true, value_parser = parse_noise_mm)]
    noise_mm: Option<f64>,
    /// Stereo: every camera's centroid noise σ per pixel coordinate, px, in [0, 50]
    /// (default: [[vision.cameras]] pixel_noise_px, 0.5).
    #[arg(long = "pixel-noise", value_name = "PX", allow_negative_numbers = true, value_parser = parse_pixel_noise)]
    pixel_noise: Option<f64>,
    /// Capture-to-delivery latency, ms, in [0, 1000] (default: [vision] latency_ms, 20).
    #[arg(long = "latency-ms", value_name = "L", allow_negative_numbers = true, value_parser = parse_latency)]
    latency_ms: Option<f64>,
    /// σ of the capture instant about the timestamp, ms, in [0, 10] (default: [vision]
    /// jitter_ms, 0.05).
    #[arg(long = "jitter-ms", value_name = "J", allow_negative_numbers = true, value_parser = parse_jitter)]
    jitter_ms: Option<f64>,
    /// Probability that a camera frame is dropped, in [0, 1] (default: [vision] drop, 0.01).
    #[arg(long, value_name = "P", allow_negative_numbers = true, value_parser = parse_probability)]
    drop: Option<f64>,
    /// Probability that a delivered frame is an outlier, in [0, 1] (default: [vision] outliers, 0.005).
    #[arg(long, value_name = "P", allow_negative_numbers = true, value_parser = parse_probability)]
    outliers: Option<f64>,
    /// Height of the fixed-height plane, m (frame M) (default: [strategy] height_m, 0.22).
    #[arg(long = "height-m", value_name = "Z", allow_negative_numbers = true, value_parser = parse_height)]
    height_m: Option<f64>,
    /// Y of the virtual plane, m (frame M) (default: [strategy] plane_y_m, 0.2).
    #[arg(long = "plane-y-m", value_name = "Y", allow_negative_numbers = true, value_parser = parse_plane_y)]
    plane_y_m: Option<f64>,
}

#[derive(Args, Debug)]
#[command(group(clap::ArgGroup::new("source").required(true).args(["states", "launcher", "tracks"])))]
struct TrialsArgs {
    /// Real ball states (DeepMind's JSON format), one trial per state.
    #[arg(long, value_name = "FILE")]
    states: Option<PathBuf>,
    /// Balls from the world's parametric launcher instead (needs --limit).
    #[arg(long, requires = "limit")]
    launcher: bool,
    /// Recorded flights (CSV or JSON, docs/real-flights.md) replayed closed loop, one trial
    /// per flight; extra camera noise only with --noise-mm.
    #[arg(long, value_name = "FILE")]
    tracks: Option<PathBuf>,
    /// With --tracks: fit the table plane from the recorded bounces and apply it.
    #[arg(long = "fit-table", requires = "tracks")]
    fit_table: bool,
    /// Run at most N trials (the first N states).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
    limit: Option<u64>,
    /// Strike strategy; several (comma-separated or repeated) run the same trials each,
    /// `all` every strategy (default: [strategy] name, fuzzy).
    #[arg(long, value_enum, value_delimiter = ',')]
    strategy: Vec<StrategyArg>,
    /// Seed of the run (each trial's world is seeded from it and the trial's index)
    /// (default: [sim] seed, 0).
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    seed: Option<u64>,
    /// Worker threads (default: all cores).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..=256))]
    threads: Option<u64>,
    /// Where to write the JSON summary; the records go to the same path with the
    /// extension `.trials.jsonl`.
    #[arg(long, value_name = "OUT")]
    json: PathBuf,
    /// The controller: the core's in f64 (default), the firmware's twin in f32 over the
    /// wire protocol in this process, or the firmware image under qemu-system-arm over its
    /// UART (docs/wire.md); not with --tracks.
    #[arg(long, value_enum, default_value = "f64")]
    controller: ControllerArg,
    /// With --controller qemu: the serial-mode firmware image (ELF).
    #[arg(
        long,
        value_name = "ELF",
        default_value = "target/thumbv7em-none-eabihf/release/pingpong-firmware-serial"
    )]
    firmware: PathBuf,
    #[command(flatten)]
    world: WorldArgs,
}

#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
enum ControllerArg {
    F64,
    F32,
    Qemu,
}

#[derive(Args, Debug)]
struct RallyArgs {
    /// Seed of the rally's world (default: [sim] seed, 0).
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    seed: Option<u64>,
    /// Stop after N robot strokes.
    #[arg(long = "max-strokes", value_name = "N", value_parser = clap::value_parser!(u32).range(1..=10_000))]
    max_strokes: u32,
    /// Strike strategy (default: [strategy] name, fuzzy).
    #[arg(long, value_enum)]
    strategy: Option<StrategyArg>,
    /// Also write the rally's record as JSON.
    #[arg(long, value_name = "OUT")]
    json: Option<PathBuf>,
    #[command(flatten)]
    world: WorldArgs,
}

fn parse_f64(s: &str) -> Result<f64, String> {
    let x: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("'{s}' is not a number"))?;
    if !x.is_finite() {
        return Err(format!("'{s}' is not a finite number"));
    }
    Ok(x)
}

fn in_range(x: f64, (lo, hi): (f64, f64)) -> bool {
    (lo..=hi).contains(&x)
}

fn parse_noise_mm(s: &str) -> Result<f64, String> {
    let x = parse_f64(s)?;
    if !in_range(x, NOISE_MM_RANGE) {
        return Err(format!("the noise σ must be in [0, 500] mm, got {x}"));
    }
    Ok(x)
}

fn parse_pixel_noise(s: &str) -> Result<f64, String> {
    let x = parse_f64(s)?;
    if !in_range(x, PIXEL_NOISE_PX_RANGE) {
        return Err(format!("the pixel noise σ must be in [0, 50] px, got {x}"));
    }
    Ok(x)
}

fn parse_latency(s: &str) -> Result<f64, String> {
    let x = parse_f64(s)?;
    if !in_range(x, LATENCY_MS_RANGE) {
        return Err(format!("the latency must be in [0, 1000] ms, got {x}"));
    }
    Ok(x)
}

fn parse_jitter(s: &str) -> Result<f64, String> {
    let x = parse_f64(s)?;
    if !in_range(x, JITTER_MS_RANGE) {
        return Err(format!("the jitter σ must be in [0, 10] ms, got {x}"));
    }
    Ok(x)
}

fn parse_probability(s: &str) -> Result<f64, String> {
    let x = parse_f64(s)?;
    if !in_range(x, PROBABILITY_RANGE) {
        return Err(format!("a probability must be in [0, 1], got {x}"));
    }
    Ok(x)
}

fn parse_height(s: &str) -> Result<f64, String> {
    let x = parse_f64(s)?;
    if !in_range(x, HEIGHT_M_RANGE) {
        return Err(format!("the strike height must be in [0.05, 1] m, got {x}"));
    }
    Ok(x)
}

fn parse_plane_y(s: &str) -> Result<f64, String> {
    let x = parse_f64(s)?;
    if !in_range(x, PLANE_Y_M_RANGE) {
        return Err(format!("the plane's Y must be in [-1, 3] m, got {x}"));
    }
    Ok(x)
}

/// An error of a run, printed as `error: …`.
#[derive(Debug)]
enum CliError {
    Config(PathBuf, ConfigFileError),
    States(PathBuf, pingpong_sim::states::LoadError),
    Tracks(PathBuf, pingpong_sim::tracks::TrackError),
    Output(PathBuf, std::io::Error),
    File(FileError),
    Trial(TrialError),
    Threads(String),
    AllFailed(String),
    Usage(&'static str),
    Bridge(pingpong_sim::bridge::BridgeError),
}

impl std::fmt::Display for CliError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CliError::Config(p, e) => write!(f, "--config {}: {e}", p.display()),
            CliError::States(p, e) => write!(f, "{}: {e}", p.display()),
            CliError::Tracks(p, e) => write!(f, "{}: {e}", p.display()),
            CliError::Output(p, e) => write!(f, "cannot write {}: {e}", p.display()),
            CliError::File(e) => write!(f, "{e}"),
            CliError::Trial(e) => write!(f, "{e}"),
            CliError::Threads(e) => write!(f, "thread pool: {e}"),
            CliError::Usage(e) => write!(f, "{e}"),
            CliError::AllFailed(e) => write!(f, "every trial failed; the first: {e}"),
            CliError::Bridge(e) => write!(f, "bridge: {e}"),
        }
    }
}

impl From<FileError> for CliError {
    fn from(e: FileError) -> Self {
        CliError::File(e)
    }
}

impl From<TrialError> for CliError {
    fn from(e: TrialError) -> Self {
        CliError::Trial(e)
    }
}

/// Why `--config FILE` could not be used.
#[derive(Debug)]
enum ConfigFileError {
    Read(FileError),
    Invalid(RunConfigError),
}

impl std::fmt::Display for ConfigFileError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ConfigFileError::Read(e) => write!(f, "cannot read it: {e}"),
            ConfigFileError::Invalid(e) => write!(f, "{e}"),
        }
    }
}

/// The run configuration of `--config FILE` (the defaults without one).
fn load_config(path: Option<&Path>) -> Result<RunConfig, CliError> {
    let Some(p) = path else {
        return Ok(RunConfig::default());
    };
    let err = |e| CliError::Config(p.to_path_buf(), e);
    let text = read_input(p).map_err(|e| err(ConfigFileError::Read(e)))?;
    RunConfig::from_toml(&text).map_err(|e| err(ConfigFileError::Invalid(e)))
}

/// The file's configuration with the command line's world options on top.
fn overridden(cfg: &RunConfig, w: &WorldArgs) -> RunConfig {
    let mut c = cfg.clone();
    let v = &mut c.vision;
    if let Some(m) = w.vision {
        v.model = match m {
            VisionArg::Isotropic => VisionModel::Isotropic,
            VisionArg::Stereo => VisionModel::Stereo,
        };
    }
    v.noise_mm = w.noise_mm.unwrap_or(v.noise_mm);
    if let Some(px) = w.pixel_noise {
        for cam in &mut v.cameras {
            cam.pixel_noise_px = px;
        }
    }
    v.latency_ms = w.latency_ms.unwrap_or(v.latency_ms);
    v.jitter_ms = w.jitter_ms.unwrap_or(v.jitter_ms);
    v.drop = w.drop.unwrap_or(v.drop);
    v.outliers = w.outliers.unwrap_or(v.outliers);
    c.strategy.height_m = w.height_m.unwrap_or(c.strategy.height_m);
    c.strategy.plane_y_m = w.plane_y_m.unwrap_or(c.strategy.plane_y_m);
    c
}

fn strategy(name: StrategyName, cfg: &RunConfig) -> Strategy<f64> {
    cfg.strategy.strategy_named(name)
}

fn records_path(out: &Path) -> PathBuf {
    out.with_extension("trials.jsonl")
}

fn write_json(w: &mut AtomicFile, v: &impl serde::Serialize) -> Result<(), CliError> {
    let path = w.path().to_path_buf();
    let io = |e: std::io::Error| CliError::Output(path.clone(), e);
    serde_json::to_writer_pretty(&mut *w, v).map_err(|e| io(e.into()))?;
    writeln!(w).map_err(io)
}

/// Prints a line on stdout; a failed print (a full disk, a closed pipe) is an error of the
/// run, not a panic.
fn say(line: &str) -> Result<(), CliError> {
    let mut out = std::io::stdout().lock();
    writeln!(out, "{line}")
        .and_then(|()| out.flush())
        .map_err(|e| CliError::Output(PathBuf::from("<stdout>"), e))
}

fn trials(a: &TrialsArgs, file: &RunConfig, config: Option<&Path>) -> Result<(), CliError> {
    // Every output is checked against the inputs before any work is done.
    let rec_path = records_path(&a.json);
    let inputs: Vec<&Path> = [config, a.states.as_deref(), a.tracks.as_deref()]
        .into_iter()
        .flatten()
        .collect();
    check_outputs(&inputs, &[&a.json, &rec_path])?;
    let cfg = overridden(file, &a.world);
    let seed = a.seed.unwrap_or(cfg.sim.seed);
    let replays = match &a.tracks {
        Some(p) => {
            let radius = cfg.sim_config().ball.model().ball.radius_m;
            let loaded =
                load_replays(p, a.fit_table, radius).map_err(|e| CliError::Tracks(p.clone(), e))?;
            if let Some(t) = &loaded.table {
                eprintln!(
                    "table fit: height {:.1} mm, tilt {:.2}° from {} bounces ({:.1} mm RMS)",
                    t.height_m * 1e3,
                    t.tilt_deg,
                    t.bounces_used,
                    t.rms_residual_m * 1e3
                );
            }
            let n = a.limit.map_or(loaded.replays.len(), |l| {
                loaded.replays.len().min(l as usize)
            });
            let sigma = a.world.noise_mm.map_or([0.0; 3], |mm| [mm * 1e-3; 3]);
            let r: Vec<Replay> = loaded
                .replays
                .into_iter()
                .take(n)
                .map(|r| r.with_noise(sigma))
                .collect();
            Some(r)
        }
        None => None,
    };
    let incoming: Vec<Incoming> = match &a.states {
        _ if replays.is_some() => Vec::new(),
        Some(p) => {
            let states = load_states(p).map_err(|e| CliError::States(p.clone(), e))?;
            let n = a
                .limit
                .map_or(states.len(), |l| states.len().min(l as usize));
            states.into_iter().take(n).map(Incoming::Real).collect()
        }
        None => vec![Incoming::Launcher; a.limit.unwrap_or(1) as usize],
    };
    // Open both outputs before the run: an unwritable directory fails at once.
    let mut out = AtomicFile::create(&a.json)?;
    let mut rec_out = AtomicFile::create(&rec_path)?;
    let base = TrialSetup::new(cfg.sim_config(), cfg.controller_config())?;
    let pool = {
        let mut b = rayon::ThreadPoolBuilder::new();
        if let Some(t) = a.threads {
            b = b.num_threads(t as usize);
        }
        b.build().map_err(|e| CliError::Threads(e.to_string()))?
    };
    let threads = pool.current_num_threads();
    let choice = match a.controller {
        ControllerArg::F64 => ControllerChoice::F64,
        ControllerArg::F32 => ControllerChoice::F32,
        ControllerArg::Qemu => ControllerChoice::Qemu(QemuOptions::new(a.firmware.clone())),
    };
    if replays.is_some() && choice != ControllerChoice::F64 {
        return Err(CliError::Trial(TrialError::Setup(
            "--tracks runs the f64 controller only (--controller f64)",
        )));
    }
    let mut strategies: Vec<StrategyName> = Vec::new();
    for n in a.strategy.iter().flat_map(|s| s.names()) {
        if !strategies.contains(n) {
            strategies.push(*n);
        }
    }
    if strategies.is_empty() {
        strategies.push(cfg.strategy.name);
    }
    let per_strategy = replays.as_ref().map_or(incoming.len(), Vec::len);
    let total = (per_strategy * strategies.len()) as u64;
    let bar = ProgressBar::new(total);
    bar.set_style(
        ProgressStyle::with_template(
            "{prefix:>13} [{bar:40}] {pos}/{len} trials  {elapsed_precise} (eta {eta})",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    let mut summaries = Vec::new();
    let mut first_error = None;
    let mut ok_trials = 0usize;
    for (k, s) in strategies.iter().enumerate() {
        let setup = base.clone().with_strategy(strategy(*s, &cfg));
        let name = setup.controller.strategy.kind().name();
        bar.set_prefix(name);
        let offset = (k * per_strategy) as u64;
        let t0 = Instant::now();
        let progress = |n: usize| bar.set_position(offset + n as u64);
        let results = pool.install(|| match &replays {
            Some(r) => run_replay_trials(&setup, seed, r, &progress),
            None => run_trials_on(&setup, seed, 0, &incoming, &choice, &progress),
        });
        let wall = t0.elapsed().as_secs_f64();
        let mut records: Vec<TrialRecord> = Vec::with_capacity(results.len());
        let mut errors = 0usize;
        for (i, r) in results.into_iter().enumerate() {
            match r {
                Ok(r) => records.push(r),
                Err(e) => {
                    errors += 1;
                    bar.suspend(|| eprintln!("warning: {name} trial {i}: {e}"));
                    first_error.get_or_insert_with(|| e.to_string());
                }
            }
        }
        ok_trials += records.len();
        for r in &records {
            let io = |e: std::io::Error| CliError::Output(rec_path.clone(), e);
            serde_json::to_writer(&mut rec_out, r).map_err(|e| io(e.into()))?;
            writeln!(rec_out).map_err(io)?;
        }
        let mut summary = summarise(name, seed, &records, errors, wall, threads);
        summary.controller = choice.name().to_string();
        summaries.push(summary);
    }
    bar.finish_and_clear();
    if ok_trials == 0 {
        return Err(CliError::AllFailed(first_error.unwrap_or_default()));
    }
    let mut iter = summaries.into_iter();
    let Some(first) = iter.next() else {
        return Err(CliError::AllFailed("no strategy".into()));
    };
    let others: Vec<_> = iter.collect();
    for s in std::iter::once(&first).chain(others.iter()) {
        eprintln!(
            "{:>13}: {} trials; legal returns: {} of {} reachable ({:.1} %), {} in all ({:.1} %); \
             median landing error {}, median strike error {} ({} inside its 2σ ellipsoid); \
             {} limit violations; \
             {:.1} s wall, {:.0}x real time ({:.0}x per core)",
            s.strategy,
            s.trials,
            s.returned_reachable,
            s.reachable,
            100.0 * s.return_rate_reachable,
            s.returned,
            100.0 * s.return_rate,
            fmt_m(s.median_landing_error_m),
            fmt_m(s.median_strike_error_m),
            s.strike_within_2sigma
                .map_or_else(|| "-".to_string(), |f| format!("{:.1} %", 100.0 * f)),
            s.limit_violations,
            s.wall_time_s,
            s.realtime_factor,
            s.realtime_factor_per_core,
        );
    }
    let mut v =
        serde_json::to_value(&first).map_err(|e| CliError::Output(a.json.clone(), e.into()))?;
    if let Some(m) = v.as_object_mut() {
        m.insert(
            "records".into(),
            serde_json::Value::String(rec_path.display().to_string()),
        );
        m.insert(
            "others".into(),
            serde_json::to_value(&others)
                .map_err(|e| CliError::Output(a.json.clone(), e.into()))?,
        );
    }
    write_json(&mut out, &v)?;
    rec_out.commit()?;
    out.commit()?;
    eprintln!("wrote {} and {}", a.json.display(), rec_path.display());
    Ok(())
}

fn fmt_m(x: Option<f64>) -> String {
    x.map_or("-".into(), |x| format!("{:.1} mm", x * 1e3))
}

fn rally(a: &RallyArgs, file: &RunConfig, config: Option<&Path>) -> Result<(), CliError> {
    if let Some(p) = &a.json {
        check_outputs(&config.into_iter().collect::<Vec<_>>(), &[p])?;
    }
    let cfg = overridden(file, &a.world);
    let out = match &a.json {
        Some(p) => Some(AtomicFile::create(p)?),
        None => None,
    };
    let name = match a.strategy.map(StrategyArg::names) {
        None => cfg.strategy.name,
        Some([one]) => *one,
        Some(_) => return Err(CliError::Usage("rally: --strategy all runs trials only")),
    };
    let setup = TrialSetup::new(cfg.sim_config(), cfg.controller_config())?
        .with_strategy(strategy(name, &cfg));
    let r = run_rally(&setup, a.seed.unwrap_or(cfg.sim.seed), a.max_strokes)?;
    for (s, reachable) in r.strokes.iter().zip(&r.strokes_reachable) {
        let land = s.landing.map_or(String::new(), |l| {
            format!(" landed {:.2} m from the target", l.distance_to_target_m)
        });
        let reach = if *reachable {
            "reachable"
        } else {
            "unreachable"
        };
        say(&format!(
            "stroke {} ({reach}): {}{land}",
            s.index,
            s.verdict.label()
        ))?;
    }
    say(&format!(
        "rally (seed {}, {}): {} legal returns, {} opponent returns, ended: {}; {} limit violations; {:.1} s simulated in {:.2} s",
        r.seed,
        r.strategy,
        r.legal_returns,
        r.opponent_hits,
        r.end,
        r.limit_violations,
        r.sim_time_s,
        r.wall_time_s
    ))?;
    if let Some(mut w) = out {
        write_json(&mut w, &r)?;
        w.commit()?;
    }
    Ok(())
}

fn derive(a: &DeriveArgs, cfg: &RunConfig) -> Result<(), CliError> {
    let states = load_states(&a.states).map_err(|e| CliError::States(a.states.clone(), e))?;
    let n = usize::try_from(a.first)
        .unwrap_or(usize::MAX)
        .min(states.len());
    let train = states.get(..n).unwrap_or(&states);
    let d = pingpong_sim::region::derive_region(train, &cfg.controller_config())
        .map_err(|e| CliError::AllFailed(e.to_string()))?;
    let r = &d.region;
    let f = |v: &pingpong_core::math::Vec3<f64>, p: usize| {
        format!("({:.p$}, {:.p$}, {:.p$})", v.x, v.y, v.z)
    };
    println!(
        "derived from {} of {} training states ({} with a strike):",
        n,
        states.len(),
        d.strikes
    );
    println!(
        "position min {} max {} m (frame M)",
        f(&r.pos_min_m, 3),
        f(&r.pos_max_m, 3)
    );
    println!(
        "velocity min {} max {} m/s",
        f(&r.vel_min_mps, 2),
        f(&r.vel_max_mps, 2)
    );
    let (m, n) = pingpong_sim::region::derive_margin_scales(train, &cfg.controller_config())
        .map_err(|e| CliError::AllFailed(e.to_string()))?;
    println!(
        "margin scales from {n} candidates: time {:.3} s, travel {:.3}, landing {:.4} m \
         (strike error {} m, velocity error {} m/s)",
        m.time_scale_s, m.travel_scale, m.landing_tol_m, m.strike_error_m, m.velocity_error_mps
    );
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    // Ctrl-C: no output is left half-written (they are temporary files until the end), and the
    // temporaries go too; one line and the shell's 130.
    let _ = ctrlc::set_handler(|| {
        if BRIDGING.load(std::sync::atomic::Ordering::SeqCst) {
            BRIDGE_STOP.store(true, std::sync::atomic::Ordering::SeqCst);
            return;
        }
        pingpong_sim::files::remove_temporaries();
        eprintln!("pingpong-sim: interrupted");
        std::process::exit(130);
    });
    let r = load_config(cli.config.as_deref()).and_then(|cfg| match &cli.command {
        Command::Trials(a) => trials(a, &cfg, cli.config.as_deref()),
        Command::Rally(a) => rally(a, &cfg, cli.config.as_deref()),
        Command::DeriveRegion(a) => derive(a, &cfg),
        Command::Bridge(a) => bridge(a),
    });
    match r {
        Ok(()) => ExitCode::SUCCESS,
        // A bad configuration file is a usage error, like a bad option (clap's status 2).
        Err(e @ (CliError::Config(..) | CliError::Usage(_))) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
