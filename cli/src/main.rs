//! `tumble`: the command-line front end of the tumble library.
//!
//! Exit codes: 0 success, 2 bad input (the case file), 1 failure while running.

use clap::{Args, Parser, Subcommand};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;
use tumble_cli::{bench, lifter_power, ranks, report, validate, validation_report, verify};

#[derive(Parser)]
#[command(
    name = "tumble",
    version,
    about = "Soft-sphere DEM for rotating drums and tumbling mills"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a case file and write its outputs.
    #[command(
        override_usage = "tumble run <CASE> --out <OUT> [--overwrite] [OPTIONS]\n       tumble run <CASE> --resume <DIR> [OPTIONS]"
    )]
    Run(RunArgs),
    /// Validate a case file and print what is derived from it, without running.
    Check {
        /// The case file (TOML).
        case: PathBuf,
    },
    /// List the contact parts a case file can select ([model] normal, normal_damping,
    /// tangential, history, rolling, adhesion) and the keys each reads, as Markdown.
    Models,
    /// List the plug-in sections a case file can hold (observers and modifiers such as
    /// [impact_spectra]) and the keys each reads, as Markdown.
    Plugins,
    /// List the wall shapes a [[wall]] can have (`kind = "plane"`, ...) and the keys each
    /// reads, as Markdown.
    Walls,
    /// Run the verification suite (Chung & Ooi benchmarks, convergence, hard cases) and write
    /// its report with plots. Exits 1 if any check fails.
    Verify(VerifyArgs),
    /// Time case files, or the scaling lifter drums: particle-steps per second and where the
    /// time goes, at each thread count.
    Bench(BenchArgs),
    /// Analyse a run's outputs: steady-window statistics of every observable, the angle of
    /// repose, the torque check, mixing and the regime, into DIR/summary.json and summary.md
    /// (with DIR/moving_average.csv, every window snapshot's free surface in DIR/surface.csv,
    /// and DIR/plots/).
    Analyze(AnalyzeArgs),
    /// Compare analysed runs: medians of contacts, power and wall forces, their relative
    /// discrepancy against the first run (the paper's metric), boxplots side by side.
    Compare(CompareArgs),
    /// The plain-drum validation (paper Tables 4-6): run the xu2010 drum at each speed,
    /// analyse every run and compare them with the experiment; writes OUT/compare/validation.md.
    Validate(ValidateArgs),
    /// Run a case split across the ranks of an `mpirun` launch (or on one rank without it)
    /// and write every particle's final state and the wall loads to FILE, in ascending id and
    /// in the shortest form that keeps every bit: the file is the same for any number of ranks
    /// and threads (docs/parallel.md).
    CheckRanks {
        /// The case file (TOML); or give --scaling.
        #[arg(required_unless_present = "scaling", conflicts_with = "scaling")]
        case: Option<PathBuf>,
        /// Instead of a case: the lifter drum of `tumble bench --scaling` with this many beads
        /// (a multiple of 10000; its slice must be prepared, by `tumble bench --scaling 10000`).
        #[arg(long)]
        scaling: Option<usize>,
        /// Where the scaling drum's prepared slice is kept.
        #[arg(long, default_value = "target/tumble-bench")]
        cache: PathBuf,
        /// Keep the slabs' first cuts (no rebalancing), e.g. to make a particle cross them.
        #[arg(long)]
        fixed_cuts: bool,
        /// Steps to run.
        #[arg(long)]
        steps: u64,
        /// Threads per rank.
        #[arg(long, default_value_t = 1, value_parser = parse_threads)]
        threads: usize,
        /// Where rank 0 writes the states (CSV).
        #[arg(long)]
        out: PathBuf,
    },
    /// Write STL geometry.
    Mesh {
        #[command(subcommand)]
        what: MeshCommand,
    },
}

#[derive(Args)]
struct RunArgs {
    /// The case file (TOML).
    case: PathBuf,
    /// Output folder (required unless --resume; created if missing). A folder that already
    /// holds files is refused unless --overwrite is given.
    #[arg(long, short, required_unless_present = "resume")]
    out: Option<PathBuf>,
    /// Run into an --out folder that holds files: first remove the outputs an earlier run or
    /// analysis wrote there (timeseries, snapshots, checkpoints, plots, summaries, liner
    /// loads, spectra, a campaign's intervals); other files are kept.
    #[arg(long, conflicts_with = "resume")]
    overwrite: bool,
    /// Continue the run in this output folder from its newest checkpoint; the result is
    /// bit-identical to an uninterrupted run.
    #[arg(long, value_name = "DIR")]
    resume: Option<PathBuf>,
    /// When to write checkpoints, instead of the case's [output] checkpoint_every: a number
    /// of steps, a wall-clock interval ("30 s", "10 min", "1 h"), "auto" (the default: a tenth
    /// of the run, 10 s to 10 min apart) or 0 (none). Only when they are written depends on
    /// it, never what the run computes.
    #[arg(long, value_name = "WHEN", value_parser = parse_cadence)]
    checkpoint_every: Option<tumble::api::output::cadence::Cadence>,
    /// No progress output.
    #[arg(long, short)]
    quiet: bool,
    /// Threads (default: every core). Results are bit-identical at any count.
    #[arg(long, value_parser = parse_threads)]
    threads: Option<usize>,
}

#[derive(Args)]
struct VerifyArgs {
    /// Fewer sweep points (under two minutes); the full suite otherwise.
    #[arg(long)]
    quick: bool,
    /// Run only these cases (t1 ... t8, thornton, microslip, history, convergence, energy,
    /// hard).
    #[arg(long, value_delimiter = ',')]
    only: Vec<String>,
    /// Folder for the plots (and report.md unless --report says otherwise).
    #[arg(long, short, default_value = "verify")]
    out: PathBuf,
    /// Where to write the Markdown report (default OUT/report.md).
    #[arg(long)]
    report: Option<PathBuf>,
}

#[derive(Args)]
struct BenchArgs {
    /// Case files (default: cases/bench/xu2010-20rpm-settled.toml and
    /// cases/bench/xu2010-mesh-20rpm-settled.toml, unless --scaling is given).
    cases: Vec<PathBuf>,
    /// Thread counts to time, e.g. 1,2.
    #[arg(long, value_delimiter = ',', default_value = "1", value_parser = parse_threads)]
    threads: Vec<usize>,
    /// Timed steps per case file run.
    #[arg(long, default_value_t = 20_000)]
    steps: u64,
    /// Untimed steps before timing.
    #[arg(long, default_value_t = 0)]
    warmup: u64,
    /// Runs of each case and thread count (all are printed).
    #[arg(long, default_value_t = 1)]
    repeat: usize,
    /// Lifter drums of these particle counts (multiples of 10000, e.g.
    /// 10000,100000,1000000), each timed over 500 steps after 10 untimed ones. The drums
    /// are copies of one turned slice of 10,000 beads side by side along the axis.
    #[arg(long, value_delimiter = ',')]
    scaling: Vec<usize>,
    /// Where the scaling drum's prepared slice is kept (it takes minutes to make).
    #[arg(long, default_value = "target/tumble-bench")]
    cache: PathBuf,
}

/// `--checkpoint-every`'s value.
/// A thread count: a whole number of at least 1 (0 would mean no thread at all).
fn parse_threads(text: &str) -> Result<usize, String> {
    match text.trim().parse::<usize>() {
        Ok(0) => {
            Err("0 threads cannot run anything: give 1 or more (the default is every core)".into())
        }
        Ok(n) => Ok(n),
        Err(_) => Err(format!(
            "\"{text}\" is not a whole number of threads: give 1 or more"
        )),
    }
}

fn parse_cadence(text: &str) -> Result<tumble::api::output::cadence::Cadence, String> {
    tumble::api::output::cadence::Cadence::parse(text).map_err(|why| {
        format!("{why}: give a number of steps, \"30 s\", \"10 min\", \"auto\" or 0")
    })
}

/// The lifter drum of `tumble bench --scaling n` from the slice prepared in `cache`, its
/// shell written to a folder of this rank's and removed once loaded.
fn scaling_scene(
    n: usize,
    cache: &std::path::Path,
    rank: usize,
) -> Result<tumble::api::Scene, String> {
    let drum = bench::ScalingDrum::default();
    let slice = drum.slice_prepared(cache).map_err(|e| {
        format!("{e}. Fix: prepare the slice once with `tumble bench --scaling 10000`")
    })?;
    let dir = std::env::temp_dir().join(format!("tumble-ranks-{}-{rank}", std::process::id()));
    let scene = drum.scene(n, &slice, &dir);
    // The scene holds the shell's triangles, read when it was loaded.
    let _ = std::fs::remove_dir_all(&dir);
    scene
}

#[derive(Args)]
struct AnalyzeArgs {
    /// The run's output folder.
    dir: PathBuf,
    /// Start of the steady window, s (default: rotation start plus one revolution, or the
    /// second half of a run too short for that).
    #[arg(long)]
    from: Option<f64>,
    /// End of the steady window, s (default: the end of the run).
    #[arg(long)]
    to: Option<f64>,
    /// The original case file, when the run's folder does not say where it is.
    #[arg(long)]
    case: Option<PathBuf>,
    /// Time of the snapshot drawn in plots/section.png, s (default: the last one).
    #[arg(long)]
    section_at: Option<f64>,
}

#[derive(Args)]
struct CompareArgs {
    /// Run folders (each analysed first unless its summary.json is readable and newer than
    /// its timeseries.csv); the first is the reference.
    #[arg(required = true, num_args = 2..)]
    dirs: Vec<PathBuf>,
    /// Folder for compare.md, compare.json and the plots.
    #[arg(long, short, default_value = "compare")]
    out: PathBuf,
    /// Start of every run's steady window, s (analyses each run again over it).
    #[arg(long)]
    from: Option<f64>,
    /// End of every run's steady window, s (analyses each run again over it).
    #[arg(long)]
    to: Option<f64>,
}

#[derive(Args)]
struct ValidateArgs {
    /// The validation set: xu2010 (the paper's plain drum against Table 6), lifter-power
    /// (the lifter drum's net power over --percents of critical speed at --fills, beside
    /// Morrell's C-model), or all (both, into OUT/xu2010 and OUT/lifter, and the report).
    #[arg(value_enum)]
    set: ValidationSet,
    /// paper: the paper's scheme (12 million steps per speed); fast: stiffness / 100 with
    /// velocity Verlet (3 million).
    #[arg(long, value_enum, default_value_t = FidelityArg::Fast)]
    fidelity: FidelityArg,
    /// The contact law: the paper's (TTIn + DDt) or Hertz-Mindlin (no slip, as LIGGGHTS
    /// `model hertz tangential history` and EDEM, with velocity Verlet).
    #[arg(long, value_enum, default_value_t = LawArg::Paper)]
    law: LawArg,
    /// Drum speeds, RPM.
    #[arg(long, value_delimiter = ',', default_value = "20,40,60,80")]
    speeds: Vec<u32>,
    /// Output folder (default: runs/validate, or runs/validate-lifter for lifter-power).
    #[arg(long, short)]
    out: Option<PathBuf>,
    /// Also write OUT/report.md with its figures in OUT/figures: the set's results in one
    /// Markdown report (`all` always writes it).
    #[arg(long)]
    report: bool,
    /// For the report: the LIGGGHTS same-state comparison's result
    /// (`bench/liggghts/same-state.py compare --out FILE`).
    #[arg(long)]
    liggghts: Option<PathBuf>,
    /// For lifter-power: bead counts, one fill each.
    #[arg(long, value_delimiter = ',', default_value = "600,1200")]
    fills: Vec<u32>,
    /// For lifter-power: drum speeds, percent of the critical speed.
    #[arg(long, value_delimiter = ',', default_value = "50,60,70,80,90")]
    percents: Vec<u32>,
    /// Folder of the shipped case files.
    #[arg(long, default_value = "cases")]
    cases: PathBuf,
    /// Threads (default: every core).
    #[arg(long, value_parser = parse_threads)]
    threads: Option<usize>,
    /// Reuse finished runs found in OUT instead of running them again.
    #[arg(long)]
    reuse: bool,
    /// speeds: the four drum speeds against Table 6. speed-error: the 20 RPM case with
    /// the stiffness divided by each --divisors value at its largest accepted step, for
    /// each integrator, timed and compared with --reference.
    #[arg(long, value_enum, default_value_t = Study::Speeds)]
    study: Study,
    /// For --study speed-error: the analysed paper-fidelity 20 RPM run.
    #[arg(long, required_if_eq("study", "speed-error"))]
    reference: Option<PathBuf>,
    /// For --study speed-error: Young's modulus divisors.
    #[arg(long, value_delimiter = ',', default_value = "1,10,100,1000")]
    divisors: Vec<f64>,
    /// For --study speed-error: integrators (forward_euler, symplectic_euler,
    /// velocity_verlet).
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "forward_euler,symplectic_euler,velocity_verlet"
    )]
    integrators: Vec<String>,
    /// For --study speed-error: run nothing, measure the settings already in OUT against
    /// --reference and rewrite the table and plots.
    #[arg(long)]
    replot: bool,
}

#[derive(Subcommand)]
enum MeshCommand {
    /// A drum about the z axis, centred at the origin, with optional lifter bars and end caps.
    /// Normals point out of the interior; with --caps the surface is closed.
    Drum {
        /// Inner diameter, m.
        #[arg(long)]
        diameter: f64,
        /// Length along z, m.
        #[arg(long)]
        length: f64,
        /// Segments of the full circle.
        #[arg(long)]
        segments: usize,
        /// Number of lifter bars (evenly spaced, the first at +x).
        #[arg(long, default_value_t = 0)]
        lifters: usize,
        /// Lifter height from the shell, m.
        #[arg(long, default_value_t = 0.0)]
        lifter_height: f64,
        /// Lifter width at the shell, m.
        #[arg(long, default_value_t = 0.0)]
        lifter_width: f64,
        /// Lifter cross-section.
        #[arg(long, value_enum, default_value_t = Profile::Rect)]
        lifter_profile: Profile,
        /// Close the drum with its two end caps (in the same file).
        #[arg(long)]
        caps: bool,
        /// Write the shell and the two caps as three files: FILE-shell.stl, FILE-back.stl
        /// (z = -L/2) and FILE-front.stl (z = +L/2).
        #[arg(long, conflicts_with = "caps")]
        split: bool,
        /// Output STL (binary).
        #[arg(short, long)]
        out: PathBuf,
    },
}

#[derive(Clone, Copy, PartialEq, clap::ValueEnum)]
enum ValidationSet {
    Xu2010,
    LifterPower,
    All,
}

#[derive(Clone, Copy, PartialEq, clap::ValueEnum)]
enum Study {
    Speeds,
    SpeedError,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum LawArg {
    Paper,
    HertzMindlin,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum FidelityArg {
    Paper,
    Fast,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum Profile {
    Rect,
    Trapezoid,
}

fn mesh_command(what: MeshCommand) -> ExitCode {
    use tumble::api::geometry::{DrumSpec, LifterProfile, Lifters, faceting_error};
    let MeshCommand::Drum {
        diameter,
        length,
        segments,
        lifters,
        lifter_height,
        lifter_width,
        lifter_profile,
        caps,
        split,
        out,
    } = what;
    let spec = DrumSpec {
        diameter,
        length,
        segments,
        lifters: (lifters > 0).then_some(Lifters {
            count: lifters,
            height: lifter_height,
            width: lifter_width,
            profile: match lifter_profile {
                Profile::Rect => LifterProfile::Rectangle,
                Profile::Trapezoid => LifterProfile::Trapezoid,
            },
        }),
    };
    let stem = out.with_extension("");
    let files: Vec<(PathBuf, Result<Vec<[tumble::Vec3; 3]>, _>)> = if split {
        let name = |suffix: &str| PathBuf::from(format!("{}-{suffix}.stl", stem.display()));
        vec![
            (name("shell"), spec.triangles(false)),
            (name("back"), spec.cap(false)),
            (name("front"), spec.cap(true)),
        ]
    } else {
        vec![(out.clone(), spec.triangles(caps))]
    };
    for (path, triangles) in files {
        let triangles = match triangles {
            Ok(t) => t,
            Err(e) => {
                eprintln!("tumble mesh drum: {e}");
                return ExitCode::from(2);
            }
        };
        if let Err(e) = tumble::api::wall::stl::write(&path, &triangles) {
            eprintln!("tumble mesh drum: cannot write {}: {e}", path.display());
            return ExitCode::from(1);
        }
        println!("wrote {} ({} triangles)", path.display(), triangles.len());
    }
    println!(
        "faceting error (sagitta) {} m = {}% of the radius",
        tumble::api::format::sig(faceting_error(diameter, segments)),
        tumble::api::format::sig(100.0 * faceting_error(diameter, segments) / (0.5 * diameter))
    );
    ExitCode::SUCCESS
}

fn bench_command(
    mut cases: Vec<PathBuf>,
    threads: &[usize],
    steps: u64,
    warmup: u64,
    repeat: usize,
    scaling: &[usize],
    cache: &std::path::Path,
) -> ExitCode {
    if cases.is_empty() && scaling.is_empty() {
        cases = vec![
            PathBuf::from("cases/bench/xu2010-20rpm-settled.toml"),
            PathBuf::from("cases/bench/xu2010-mesh-20rpm-settled.toml"),
        ];
    }
    let mut results = Vec::new();
    let mut timed = |name: String, scene: &tumble::api::Scene, warmup: u64, steps: u64| {
        for &t in threads {
            for _ in 0..repeat.max(1) {
                match bench::run(&name, scene, warmup, steps, t) {
                    Ok(r) => {
                        eprintln!(
                            "{}",
                            bench::table(std::slice::from_ref(&r))
                                .lines()
                                .nth(1)
                                .unwrap_or("")
                        );
                        results.push(r);
                    }
                    Err(e) => {
                        eprintln!("tumble bench: {name}: {e}");
                        return false;
                    }
                }
            }
        }
        true
    };
    for case in &cases {
        let scene = match tumble::api::load(case) {
            Ok(s) => s,
            Err(e) => {
                eprint!("{e}");
                return ExitCode::from(2);
            }
        };
        if !timed(case.display().to_string(), &scene, warmup, steps) {
            return ExitCode::from(1);
        }
    }
    if let Some((n, e)) = scaling.iter().find_map(|&n| {
        bench::whole_slices(n, bench::SLICE_BEADS)
            .err()
            .map(|e| (n, e))
    }) {
        eprintln!("tumble bench: --scaling {n}: {e}");
        return ExitCode::from(2);
    }
    if !scaling.is_empty() {
        let drum = bench::ScalingDrum::default();
        let workers = threads.iter().copied().max().unwrap_or(1);
        // The progress line, when the slice has to be prepared, ends with a newline.
        let mut prepared = false;
        let slice = drum.slice(cache, workers, |f| {
            prepared = true;
            eprint!(
                "\rpreparing the scaling drum's slice (once, kept in {}): {:3.0}%",
                cache.display(),
                100.0 * f
            )
        });
        if prepared {
            eprintln!();
        }
        let slice = match slice {
            Ok(s) => s,
            Err(e) => {
                eprintln!("tumble bench: {e}");
                return ExitCode::from(1);
            }
        };
        let dir = std::env::temp_dir().join(format!("tumble-bench-{}", std::process::id()));
        for &n in scaling {
            let scene = match drum.scene(n, &slice, &dir) {
                Ok(s) => s,
                Err(e) => {
                    eprintln!("tumble bench: {e}");
                    return ExitCode::from(1);
                }
            };
            if !timed(format!("lifter drum, {n} beads"), &scene, 10, 500) {
                return ExitCode::from(1);
            }
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
    print!("{}", bench::table(&results));
    ExitCode::SUCCESS
}

fn format_duration(seconds: f64) -> String {
    let s = seconds.max(0.0).round() as u64;
    if s >= 3600 {
        format!("{}h{:02}m", s / 3600, (s % 3600) / 60)
    } else if s >= 60 {
        format!("{}m{:02}s", s / 60, s % 60)
    } else {
        format!("{s}s")
    }
}

/// The default thread count: every core the system reports.
fn every_core() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

fn analyze_command(args: AnalyzeArgs) -> ExitCode {
    let AnalyzeArgs {
        dir,
        from,
        to,
        case,
        section_at,
    } = args;
    use tumble::api::analysis::summary;
    if dir.join("campaign.csv").exists() {
        return match tumble::api::analysis::campaign::analyze(&dir, case.as_deref()) {
            Ok(md) => {
                print!("{md}");
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("tumble analyze: {e}");
                ExitCode::from(2)
            }
        };
    }
    let options = summary::AnalyzeOptions {
        case,
        from,
        to,
        section_at,
        ..Default::default()
    };
    match summary::analyze(&dir, &options).and_then(|s| {
        summary::write(&dir, &s)?;
        summary::write_plots(&dir, &s, &options)?;
        Ok(s)
    }) {
        Ok(s) => {
            print!("{}", summary::markdown(&s));
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("tumble analyze: {e}");
            ExitCode::from(2)
        }
    }
}

fn fidelity(arg: FidelityArg) -> validate::Fidelity {
    match arg {
        FidelityArg::Paper => validate::Fidelity::Paper,
        FidelityArg::Fast => validate::Fidelity::Fast,
    }
}

fn validate_log(line: &str) {
    eprintln!("tumble validate: {line}");
}

/// What failed, printed, as the exit code.
fn validate_failed(e: impl std::fmt::Display) -> ExitCode {
    eprintln!("tumble validate: {e}");
    ExitCode::from(1)
}

fn lifter_options(args: &ValidateArgs, out: PathBuf) -> lifter_power::LifterOptions {
    lifter_power::LifterOptions {
        cases: args.cases.clone(),
        out,
        threads: args.threads.unwrap_or_else(every_core),
        fills: args.fills.clone(),
        percents: args.percents.clone(),
        fidelity: fidelity(args.fidelity),
        reuse: args.reuse,
    }
}

fn xu2010_options(args: &ValidateArgs, out: PathBuf) -> validate::ValidateOptions {
    validate::ValidateOptions {
        fidelity: fidelity(args.fidelity),
        law: match args.law {
            LawArg::Paper => validate::Law::Paper,
            LawArg::HertzMindlin => validate::Law::HertzMindlin,
        },
        cases: args.cases.clone(),
        out,
        threads: args.threads.unwrap_or_else(every_core),
        speeds: args.speeds.clone(),
        reuse: args.reuse,
    }
}

/// Runs the drum set; prints its report and returns its report section.
fn run_xu2010(options: &validate::ValidateOptions) -> Result<validation_report::Section, ExitCode> {
    let summaries = validate::xu2010(options, validate_log).map_err(validate_failed)?;
    print!(
        "{}",
        validate::report(&summaries, options.fidelity, options.law)
    );
    let runs: Vec<(u32, String)> = options
        .speeds
        .iter()
        .map(|&rpm| {
            (
                rpm,
                options.law.case(options.fidelity, &options.cases, rpm).1,
            )
        })
        .collect();
    let title = format!(
        "The drum against Table 6 ({}, {} fidelity)",
        options.law.name(),
        options.fidelity.name()
    );
    Ok(validation_report::xu2010_section(
        &options.out,
        &runs,
        &title,
    ))
}

/// Runs the lifter power set; prints its table and returns its report section.
fn run_lifter(
    options: &lifter_power::LifterOptions,
) -> Result<validation_report::Section, ExitCode> {
    let points = lifter_power::lifter_power(options, validate_log).map_err(validate_failed)?;
    print!("{}", lifter_power::report(&points, options.fidelity));
    Ok(validation_report::lifter_section(&options.out))
}

fn speed_error_command(args: &ValidateArgs, out: &std::path::Path) -> ExitCode {
    let Some(reference) = &args.reference else {
        eprintln!("tumble validate: --study speed-error needs --reference DIR");
        return ExitCode::from(2);
    };
    let reference = match tumble::api::analysis::summary::read(reference) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("tumble validate: {e} (run tumble analyze on it first)");
            return ExitCode::from(2);
        }
    };
    let divisors = if args.replot {
        &[][..]
    } else {
        &args.divisors[..]
    };
    let paper = args.cases.join("xu2010-20rpm.toml");
    let threads = args.threads.unwrap_or_else(every_core);
    match validate::speed_error(
        &paper,
        &reference,
        divisors,
        &args.integrators,
        out,
        threads,
        validate_log,
    ) {
        Ok(_) => ExitCode::SUCCESS,
        Err(e) => validate_failed(e),
    }
}

fn validate_command(args: ValidateArgs) -> ExitCode {
    let default_out = match args.set {
        ValidationSet::Xu2010 => "runs/validate",
        ValidationSet::LifterPower => "runs/validate-lifter",
        ValidationSet::All => "runs/validate-all",
    };
    let out = args.out.clone().unwrap_or_else(|| default_out.into());
    if args.study == Study::SpeedError {
        return speed_error_command(&args, &out);
    }
    let sections = match args.set {
        ValidationSet::Xu2010 => run_xu2010(&xu2010_options(&args, out.clone())).map(|s| vec![s]),
        ValidationSet::LifterPower => {
            run_lifter(&lifter_options(&args, out.clone())).map(|s| vec![s])
        }
        ValidationSet::All => {
            run_xu2010(&xu2010_options(&args, out.join("xu2010"))).and_then(|a| {
                Ok(vec![
                    a,
                    run_lifter(&lifter_options(&args, out.join("lifter")))?,
                ])
            })
        }
    };
    let mut sections = match sections {
        Ok(s) => s,
        Err(code) => return code,
    };
    if !(args.report || args.set == ValidationSet::All) {
        return ExitCode::SUCCESS;
    }
    if let Some(file) = &args.liggghts {
        sections.push(validation_report::liggghts_section(file));
    }
    let command: Vec<String> = std::env::args().collect();
    match validation_report::write(&out, &command.join(" "), &sections) {
        Ok(path) => {
            eprintln!("tumble validate: report in {}", path.display());
            ExitCode::SUCCESS
        }
        Err(e) => validate_failed(e),
    }
}

/// A run's summary for `compare`: its `summary.json` when that is readable and newer than
/// its `timeseries.csv` and no window is asked for; else the run analysed again (and the
/// summary rewritten), with the reason printed.
fn compare_summary(
    dir: &std::path::Path,
    from: Option<f64>,
    to: Option<f64>,
) -> Result<tumble::api::analysis::summary::Summary, tumble::api::analysis::AnalysisError> {
    use tumble::api::analysis::summary;
    let modified = |name: &str| {
        std::fs::metadata(dir.join(name))
            .and_then(|m| m.modified())
            .ok()
    };
    let reason = if from.is_some() || to.is_some() {
        "the window asked for".to_string()
    } else if modified("summary.json").is_none() {
        "no summary.json".to_string()
    } else if modified("timeseries.csv") > modified("summary.json") {
        "summary.json is older than timeseries.csv".to_string()
    } else {
        match summary::read(dir) {
            Ok(s) => return Ok(s),
            Err(e) => format!("summary.json unreadable ({e})"),
        }
    };
    eprintln!("tumble compare: analysing {} ({reason})", dir.display());
    let options = summary::AnalyzeOptions {
        from,
        to,
        ..Default::default()
    };
    let s = summary::analyze(dir, &options)?;
    summary::write(dir, &s)?;
    Ok(s)
}

fn compare_command(args: CompareArgs) -> ExitCode {
    let CompareArgs {
        dirs,
        out,
        from,
        to,
    } = args;
    use tumble::api::analysis::compare;
    let mut summaries = Vec::new();
    for dir in &dirs {
        match compare_summary(dir, from, to) {
            Ok(s) => summaries.push(s),
            Err(e) => {
                eprintln!("tumble compare: {e}");
                return ExitCode::from(2);
            }
        }
    }
    let c = compare::compare(&summaries);
    if let Err(e) = compare::write(&out, &summaries, &c) {
        eprintln!("tumble compare: {e}");
        return ExitCode::from(1);
    }
    print!("{}", compare::markdown(&c));
    ExitCode::SUCCESS
}

fn verify_command(args: VerifyArgs) -> ExitCode {
    let VerifyArgs {
        quick,
        only,
        out,
        report: report_path,
    } = args;
    use verify::{Effort, report, suite};
    if let Some(bad) = only
        .iter()
        .find(|o| !verify::ALL.iter().any(|(n, _)| n == o))
    {
        eprintln!(
            "tumble verify: no case named {bad:?}; cases are {:?}",
            verify::ALL.iter().map(|(n, _)| *n).collect::<Vec<_>>()
        );
        return ExitCode::from(2);
    }
    let effort = if quick { Effort::Quick } else { Effort::Full };
    let start = Instant::now();
    let results = suite(effort, &only);
    print!("{}", report::table(&results));
    let heading = if quick {
        "Verification report (quick)"
    } else {
        "Verification report"
    };
    let markdown = report_path.unwrap_or_else(|| out.join("report.md"));
    // Plots are linked relative to the report.
    let prefix = markdown
        .parent()
        .and_then(|p| out.strip_prefix(p).ok())
        .map(|p| {
            let s = p.display().to_string();
            if s.is_empty() { s } else { format!("{s}/") }
        })
        .unwrap_or_else(|| format!("{}/", out.display()));
    if let Err(e) = report::write(&results, &out, &markdown, &prefix, heading) {
        eprintln!("tumble verify: {e}");
        return ExitCode::from(1);
    }
    println!(
        "report: {} ({:.0} s)",
        markdown.display(),
        start.elapsed().as_secs_f64()
    );
    if results.iter().all(|r| r.passed()) {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    }
}

/// Refuses an --out folder that holds files, unless `overwrite`, which removes tumble's
/// earlier outputs from it first (nothing else).
fn prepare_out(out: &std::path::Path, overwrite: bool, quiet: bool) -> Result<(), ExitCode> {
    use tumble::api::folder::{self, Prepared};
    let prepared = folder::prepare(out, overwrite).map_err(|e| {
        eprintln!("tumble: {}: {e}", out.display());
        ExitCode::from(2)
    })?;
    let contents = match prepared {
        Prepared::Empty => return Ok(()),
        Prepared::Cleared(removed) => {
            if !quiet && !removed.is_empty() {
                eprintln!(
                    "tumble: --overwrite: removed {} from {}",
                    removed.join(", "),
                    out.display()
                );
            }
            return Ok(());
        }
        Prepared::Occupied(contents) => contents,
    };
    let mut names = contents.outputs.clone();
    names.extend(contents.others.iter().cloned());
    let shown = names.iter().take(5).cloned().collect::<Vec<_>>().join(", ");
    let more = names.len().saturating_sub(5);
    let checkpointed = !tumble::api::output::checkpoint::CheckpointDir::new(out)
        .list()
        .is_empty();
    let resume = if checkpointed {
        format!(
            ", --resume {} to continue its checkpointed run",
            out.display()
        )
    } else {
        String::new()
    };
    eprintln!(
        "tumble: --out {} already holds {shown}{}. Fix: --overwrite to replace tumble's outputs \
         there (other files are kept){resume}, or another --out folder",
        out.display(),
        if more > 0 {
            format!(" and {more} more")
        } else {
            String::new()
        },
    );
    Err(ExitCode::from(2))
}

fn run_command(args: RunArgs, ranks: &ranks::Ranks) -> ExitCode {
    let RunArgs {
        case,
        out,
        resume,
        quiet,
        threads,
        overwrite,
        checkpoint_every,
    } = args;
    // Under mpirun, rank 0 prepares the folder and reports; the others follow quietly.
    let root = ranks.rank() == 0;
    let quiet = quiet || !root;
    let out = match (out, &resume) {
        (Some(o), Some(r)) if o != *r => {
            eprintln!(
                "tumble: --out {} and --resume {} differ. Fix: give one folder",
                o.display(),
                r.display()
            );
            return ExitCode::from(2);
        }
        (Some(o), _) => o,
        (None, Some(r)) => r.clone(),
        (None, None) => unreachable!("clap requires --out unless --resume"),
    };
    if resume.is_none() {
        let prepared = match root {
            true => prepare_out(&out, overwrite, quiet),
            false => Ok(()),
        };
        if ranks.any(prepared.is_err()) {
            return prepared.err().unwrap_or(ExitCode::from(2));
        }
    }
    let threads = threads.unwrap_or_else(every_core);
    let mut scene = match tumble::api::load(&case) {
        Ok(s) => s,
        Err(e) => {
            eprint!("{e}");
            return ExitCode::from(2);
        }
    };
    if let Some(cadence) = checkpoint_every {
        scene.checkpoint = cadence;
    }
    let steps = scene.steps();
    for n in &scene.notes {
        eprintln!("note: {n}");
    }
    for w in &scene.warnings {
        eprintln!("warning: {w}");
    }
    if let Some(dir) = resume.as_ref().filter(|_| scene.campaign.is_none())
        && let Some(line) = complete_line(dir, &scene, &case)
    {
        if root {
            eprintln!("{line}");
        }
        return ExitCode::SUCCESS;
    }
    let bar = progress_bar(steps, quiet);
    if !quiet {
        eprintln!(
            "tumble: {} spheres, {} walls, {} steps of {} s, {} thread{} -> {}",
            scene.particles.len(),
            scene.walls.len(),
            steps,
            tumble::api::format::sig(scene.dt),
            threads,
            if threads == 1 { "" } else { "s" },
            out.display()
        );
    }
    let options = tumble::api::RunOptions {
        threads,
        resume: resume.is_some(),
        stop: Some(stop_on_signal()),
        // So that a run extended later (a longer duration, --resume) goes on from its end.
        final_checkpoint: !matches!(scene.checkpoint, tumble::api::output::cadence::Cadence::Off),
        ..Default::default()
    };
    let mut report = progress_report(bar.clone(), quiet);
    // A resumed run says where it continues from (at its first report) and how much
    // simulated time the interrupted run had gone beyond it.
    let reached = resume
        .as_ref()
        .and_then(|dir| last_time(&series_to_resume(dir, &scene)?));
    let mut announce = (resume.is_some() && !quiet).then_some((bar.clone(), scene.dt, reached));
    let mut report = move |prefix: &str, p: &tumble::api::Progress<'_>| {
        if let Some((bar, dt, reached)) = announce.take() {
            let line = resume_line(p.first_step, dt, reached);
            match bar {
                Some(bar) => bar.println(line),
                None => eprintln!("{line}"),
            }
        }
        report(prefix, p)
    };
    if let Some(campaign) = &scene.campaign {
        if ranks.size() > 1 {
            if root {
                eprintln!(
                    "error: {}: a wear campaign ([campaign]) runs on one rank only. Fix: run \
                     it without mpirun, or with mpirun -np 1",
                    case.display()
                );
            }
            return ExitCode::from(2);
        }
        let intervals = campaign.intervals;
        let result = tumble::api::campaign::run_campaign(&scene, &out, &options, |k, p| {
            report(&format!("interval {}/{intervals}, ", k + 1), p)
        });
        if let Some(bar) = &bar {
            bar.finish_and_clear();
        }
        return campaign_outcome(result, &case, &out, quiet);
    }
    let ending = Ending {
        case: &case,
        out: &out,
        // What final.csv was before the run, to tell afterwards whether the run wrote it.
        final_before: modified(&out.join("final.csv")),
        resume: resume.is_some(),
        quiet,
    };
    let result = ranks.run(&scene, &out, &options, |p| report("", p));
    if let Some(bar) = &bar {
        bar.finish_and_clear();
    }
    match root {
        true => run_outcome(result, &ending),
        false => ExitCode::from(result.map_or(1, |_| 0)),
    }
}

/// What [`run_outcome`] says a run's end from.
struct Ending<'a> {
    case: &'a std::path::Path,
    out: &'a std::path::Path,
    /// When `out/final.csv` was last modified before the run, if it existed.
    final_before: Option<std::time::SystemTime>,
    resume: bool,
    quiet: bool,
}

/// The progress of a run as a bar's message or, without a bar, a line every 10 s; `prefix`
/// goes before the message (a campaign's interval).
fn progress_report(
    bar: Option<indicatif::ProgressBar>,
    quiet: bool,
) -> impl FnMut(&str, &tumble::api::Progress<'_>) {
    let mut last_line = Instant::now();
    // The ETA from the last 30 s of steps, not the run's average (steps get dearer as
    // contacts build up).
    let mut recent = tumble_cli::progress::RecentRate::new(30.0);
    move |prefix, p| {
        let rate = recent.add(p.elapsed, p.step);
        let eta =
            tumble_cli::progress::RecentRate::eta(rate, p.steps_per_second(), p.steps - p.step);
        let msg = format!(
            "{prefix}t = {:.4}/{} s, {:.0} steps/s, {} contacts, ETA {}",
            p.time,
            p.duration,
            if rate.is_finite() {
                rate
            } else {
                p.steps_per_second()
            },
            p.sample.contacts_all,
            format_duration(eta)
        );
        if let Some(bar) = &bar {
            bar.set_length(p.steps);
            bar.set_position(p.step);
            bar.set_message(msg);
        } else if !quiet && (last_line.elapsed().as_secs_f64() > 10.0 || p.step == p.steps) {
            last_line = Instant::now();
            eprintln!("{:5.1}% {msg}", 100.0 * p.step as f64 / p.steps as f64);
        }
    }
}

/// What a campaign's end says, and its exit code (as [`run_outcome`]).
fn campaign_outcome(
    result: Result<tumble::api::campaign::CampaignSummary, tumble::api::RunError>,
    case: &std::path::Path,
    out: &std::path::Path,
    quiet: bool,
) -> ExitCode {
    match result {
        Ok(summary) => {
            if let Some(c) = &summary.stopped {
                return stopped(case, out, c);
            }
            if !quiet {
                eprintln!(
                    "done: {} intervals of the wear campaign (from interval {}); the worn \
                     liners are in {}/interval-*/worn, the table in {}",
                    summary.done,
                    summary.first,
                    out.display(),
                    out.join("campaign.csv").display()
                );
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("tumble: campaign stopped: {e}");
            ExitCode::from(1)
        }
    }
}

/// A run or campaign stopped by a signal: how to continue, and exit code 130.
fn stopped(
    case: &std::path::Path,
    out: &std::path::Path,
    checkpoint: &std::path::Path,
) -> ExitCode {
    eprintln!(
        "tumble: stopped; continue with: tumble run {} --resume {} (checkpoint {})",
        case.display(),
        out.display(),
        checkpoint.display()
    );
    ExitCode::from(130)
}

/// When the file at `path` was last modified, if it exists.
fn modified(path: &std::path::Path) -> Option<std::time::SystemTime> {
    std::fs::metadata(path).and_then(|m| m.modified()).ok()
}

/// The time series a `--resume` of `dir` continues: the run's, or for a wear campaign that of
/// the first interval not done (`OUT/interval-K/timeseries.csv`), if any is left.
fn series_to_resume(dir: &std::path::Path, scene: &tumble::api::Scene) -> Option<PathBuf> {
    let Some(campaign) = &scene.campaign else {
        return Some(dir.join("timeseries.csv"));
    };
    let interval = |k| tumble::api::campaign::interval_dir(dir, k);
    let k = (0..campaign.intervals).find(|&k| !interval(k).join("wear.csv").exists())?;
    Some(interval(k).join("timeseries.csv"))
}

/// The simulated time of the last row of the time series at `path`, if it has one.
fn last_time(path: &std::path::Path) -> Option<f64> {
    let text = std::fs::read_to_string(path).ok()?;
    let last = text.lines().rev().find(|l| !l.trim().is_empty())?;
    last.split(',').next()?.trim().parse().ok()
}

/// What a resumed run says when it starts: the step and time it continues from, and the
/// simulated time the interrupted run had written beyond it (`reached`: its time series' last
/// row), which this run simulates again.
fn resume_line(first_step: u64, dt: f64, reached: Option<f64>) -> String {
    let from = first_step as f64 * dt;
    let lost = match reached {
        Some(t) if t > from => format!(
            "the interrupted run's outputs had reached t = {t:.6} s, so {:.6} s of simulated time \
             are run again",
            t - from
        ),
        Some(_) => "no simulated time is lost".to_string(),
        None => "the interrupted run left no time series".to_string(),
    };
    format!("tumble: resuming at step {first_step} (t = {from:.6} s); {lost}")
}

/// What a run's end says, and its exit code: 0 done, 130 stopped by a signal (with how to
/// continue), 1 stopped by an error. Every file it names exists.
fn run_outcome(
    result: Result<tumble::api::RunSummary, tumble::api::RunError>,
    end: &Ending<'_>,
) -> ExitCode {
    let summary = match result {
        Ok(summary) => summary,
        Err(e) if end.resume && e.is_from_reading_a_checkpoint() => {
            eprintln!("tumble: cannot resume: {e}");
            // No readable checkpoint (a mismatched case has its own fix).
            if matches!(e, tumble::api::RunError::Checkpoint(_)) {
                eprintln!("{}", start_again(end));
            }
            return ExitCode::from(1);
        }
        Err(e) => {
            eprintln!("tumble: run stopped: {e}");
            // Only a state this run wrote (a run that fails before its first step writes none).
            // Its modification time changed, rather than is later than the run's start: file
            // times come from a coarser clock, a few ms behind.
            let last = end.out.join("final.csv");
            let now = modified(&last);
            if now.is_some() && now != end.final_before {
                eprintln!("the last state is in {}", last.display());
            }
            return ExitCode::from(1);
        }
    };
    if let (Some(skipped), Some(from)) = (&summary.skipped_checkpoint, &summary.resumed_from) {
        eprintln!("warning: {skipped}; resumed from {}", from.display());
    }
    for line in &summary.flow {
        // A modifier's report line is a warning unless it says it is a note.
        if line.starts_with("note: ") {
            eprintln!("{line}");
        } else {
            eprintln!("warning: {line}");
        }
    }
    if let Some(c) = &summary.stopped {
        return stopped(end.case, end.out, c);
    }
    if !end.quiet {
        eprintln!(
            "done: {} steps in {} ({} particle-steps/s), {} neighbour list builds, model {}{}",
            summary.steps,
            format_duration(summary.wall_seconds),
            tumble::api::format::sig(summary.particle_steps_per_second()),
            summary.neighbor_builds,
            summary.model,
            checkpoint_cost(&summary),
        );
        eprintln!("{}", outputs_line(end.out));
    }
    ExitCode::SUCCESS
}

/// What `--resume` of a run that has reached its case's end says, if it has: nothing is
/// run, and nothing written.
fn complete_line(
    dir: &std::path::Path,
    scene: &tumble::api::Scene,
    case: &std::path::Path,
) -> Option<String> {
    let checkpoints = tumble::api::output::checkpoint::CheckpointDir::new(dir);
    let (path, checkpoint, _) = checkpoints.latest().ok()?;
    let at = &checkpoint.simulation;
    let sig = tumble::api::format::sig;
    (at.step >= scene.steps()).then(|| {
        format!(
            "tumble: the run in {} is complete: its newest checkpoint ({}) is at t = {} s (step \
             {}), and {} ends at t = {} s. Nothing to do; to go on, raise [simulation] duration \
             and --resume again",
            dir.display(),
            path.display(),
            sig(at.time),
            at.step,
            case.display(),
            sig(scene.duration)
        )
    })
}

/// What to do when a folder has nothing to resume from: start again, into it.
fn start_again(end: &Ending<'_>) -> String {
    let has_run = end.out.join("timeseries.csv").exists();
    format!(
        "{}start it with: tumble run {} --out {}{}",
        match has_run {
            true => "the run there cannot continue; ",
            false => "no run has written there; ",
        },
        end.case.display(),
        end.out.display(),
        if has_run { " --overwrite" } else { "" }
    )
}

/// Where the outputs are: the folder, tumble's files in it, and the newest checkpoint (to go
/// on from, after raising the duration).
fn outputs_line(out: &std::path::Path) -> String {
    let names: Vec<String> = tumble::api::folder::contents(out)
        .map(|c| c.outputs)
        .unwrap_or_default()
        .into_iter()
        .map(|n| match out.join(&n).is_dir() {
            true => format!("{n}/"),
            false => n,
        })
        .collect();
    let newest = tumble::api::output::checkpoint::CheckpointDir::new(out)
        .list()
        .pop();
    format!(
        "the outputs are in {}: {}{}",
        out.display(),
        names.join(", "),
        match newest {
            Some(c) => format!(
                "; the newest checkpoint is {} (raise duration and --resume to go on)",
                c.display()
            ),
            None => String::new(),
        }
    )
}

/// What the run's checkpoints cost, for its last line ("" when it wrote none).
fn checkpoint_cost(summary: &tumble::api::RunSummary) -> String {
    let share = 100.0 * summary.checkpoint_seconds / summary.wall_seconds.max(1e-9);
    match summary.checkpoints_written {
        0 => String::new(),
        n => format!(
            "; {n} checkpoint{} in {:.3} s ({share:.2}% of the run{})",
            if n == 1 { "" } else { "s" },
            summary.checkpoint_seconds,
            match share > 100.0 * tumble::api::output::cadence::Cadence::MAX_COST {
                true => ": a longer checkpoint_every would cost less",
                false => "",
            }
        ),
    }
}

/// A progress bar on a terminal (none when quiet or piped).
fn progress_bar(steps: u64, quiet: bool) -> Option<indicatif::ProgressBar> {
    (std::io::stderr().is_terminal() && !quiet).then(|| {
        let bar = indicatif::ProgressBar::new(steps);
        bar.set_style(
            indicatif::ProgressStyle::with_template("{bar:40.cyan/blue} {percent:>3}% {msg}")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        bar
    })
}

/// Ctrl-C or SIGTERM: the flag that stops the run at the end of the step with a checkpoint;
/// twice: exit now.
fn stop_on_signal() -> &'static AtomicBool {
    static STOP: AtomicBool = AtomicBool::new(false);
    let handler = ctrlc::set_handler(|| {
        if STOP.swap(true, Ordering::SeqCst) {
            std::process::exit(130);
        }
        eprintln!(
            "\ntumble: stopping at the end of this step and writing a checkpoint (again to abort)"
        );
    });
    if let Err(e) = handler {
        eprintln!(
            "warning: cannot catch Ctrl-C ({e}); an interrupted run resumes from its last checkpoint"
        );
    }
    &STOP
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let ranks = match ranks::start() {
        Ok(r) => r,
        Err(code) => return code,
    };
    if !matches!(cli.command, Command::CheckRanks { .. } | Command::Run(_))
        && let Err(code) = ranks.refuse_many(std::env::args().nth(1).as_deref().unwrap_or(""))
    {
        return code;
    }
    match cli.command {
        Command::CheckRanks {
            case,
            scaling,
            cache,
            fixed_cuts,
            steps,
            threads,
            out,
        } => {
            let scene = match (case, scaling) {
                (Some(case), _) => tumble::api::load(&case).map_err(|e| e.to_string()),
                (None, Some(n)) => scaling_scene(n, &cache, ranks.rank()),
                (None, None) => Err("give a case file or --scaling N".into()),
            };
            match scene {
                Ok(scene) => ranks.check(scene, steps, threads, fixed_cuts, &out),
                Err(e) => {
                    eprintln!("tumble check-ranks: {e}");
                    ExitCode::from(2)
                }
            }
        }
        Command::Mesh { what } => mesh_command(what),
        Command::Analyze(args) => analyze_command(args),
        Command::Validate(args) => validate_command(args),
        Command::Compare(args) => compare_command(args),
        Command::Bench(BenchArgs {
            cases,
            threads,
            steps,
            warmup,
            repeat,
            scaling,
            cache,
        }) => bench_command(cases, &threads, steps, warmup, repeat, &scaling, &cache),
        Command::Verify(args) => verify_command(args),
        Command::Models => {
            print!("{}", tumble::api::contact::catalog::markdown());
            ExitCode::SUCCESS
        }
        Command::Walls => {
            print!("{}", tumble::api::wall::markdown());
            ExitCode::SUCCESS
        }
        Command::Plugins => {
            print!("{}", tumble::api::features::markdown());
            ExitCode::SUCCESS
        }
        Command::Check { case } => match tumble::api::load(&case) {
            Ok(scene) => {
                print!("{}", report::check_report(&scene));
                println!("\nok: {} is valid", case.display());
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprint!("{e}");
                ExitCode::from(2)
            }
        },
        Command::Run(args) => run_command(args, &ranks),
    }
}
