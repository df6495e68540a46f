//! The ranks of an `mpirun` launch (feature `mpi`; issue 26, docs/parallel.md), and
//! `tumble check-ranks`, which runs a case split across them and writes every particle's
//! final state, so that launches on different rank counts can be compared byte for byte.
//!
//! With the feature, MPI is initialised (`MPI_THREAD_SERIALIZED`: a rank's collective calls
//! come from one thread at a time, but not always the main one) before any command runs and
//! finalised when the returned guard drops.

use std::fmt::Write as _;
use std::path::Path;
use std::process::ExitCode;
use tumble::api::parallel::{Communicator, Decomposed};

/// Holds MPI initialised (nothing without the feature).
pub struct Ranks {
    #[cfg(feature = "mpi")]
    universe: mpi::environment::Universe,
}

/// Initialises MPI (with the feature).
pub fn start() -> Result<Ranks, ExitCode> {
    #[cfg(feature = "mpi")]
    {
        let Some((universe, level)) = mpi::initialize_with_threading(mpi::Threading::Serialized)
        else {
            eprintln!("error: MPI was initialised before tumble started");
            return Err(ExitCode::from(1));
        };
        if level < mpi::Threading::Serialized {
            eprintln!(
                "error: this MPI offers thread level {level:?}; tumble needs Serialized \
                 (Open MPI offers it unless built without thread support)"
            );
            return Err(ExitCode::from(1));
        }
        Ok(Ranks { universe })
    }
    #[cfg(not(feature = "mpi"))]
    Ok(Ranks {})
}

impl Ranks {
    /// The number of ranks launched (1 without MPI).
    pub fn size(&self) -> usize {
        #[cfg(feature = "mpi")]
        {
            use mpi::traits::Communicator as _;
            self.universe.world().size() as usize
        }
        #[cfg(not(feature = "mpi"))]
        1
    }

    /// This process's rank (0 without MPI).
    pub fn rank(&self) -> usize {
        #[cfg(feature = "mpi")]
        {
            use mpi::traits::Communicator as _;
            self.universe.world().rank() as usize
        }
        #[cfg(not(feature = "mpi"))]
        0
    }

    /// Refuses a command that runs on one rank only when launched on several: N ranks would
    /// each run the whole case and write the same folder.
    pub fn refuse_many(&self, command: &str) -> Result<(), ExitCode> {
        if self.size() > 1 {
            if self.rank() == 0 {
                eprintln!(
                    "error: started on {} ranks, but `tumble {command}` runs on one rank only \
                     (`tumble run` and `tumble check-ranks` run on many: docs/parallel.md). \
                     Fix: run it without mpirun, or with `mpirun -np 1`",
                    self.size()
                );
            }
            return Err(ExitCode::from(2));
        }
        Ok(())
    }

    /// Whether `failed` holds on any rank (a collective call under MPI).
    pub fn any(&self, failed: bool) -> bool {
        #[cfg(feature = "mpi")]
        {
            let mut flag = [failed as i64];
            self.communicator().sum_i64(&mut flag);
            flag[0] > 0
        }
        #[cfg(not(feature = "mpi"))]
        failed
    }

    /// Runs `scene` as `tumble run` does: with MPI, split across the launched ranks (any
    /// number, one included, so that the outputs are the same bytes for every rank count;
    /// docs/parallel.md), rank 0 writing the outputs; without, undivided.
    pub fn run(
        &self,
        scene: &tumble::api::Scene,
        out: &Path,
        options: &tumble::api::RunOptions<'_>,
        on_progress: impl FnMut(&tumble::api::Progress<'_>) + Send,
    ) -> Result<tumble::api::RunSummary, tumble::api::RunError> {
        #[cfg(feature = "mpi")]
        {
            let comm = self.communicator();
            let observers = match comm.rank() {
                0 => tumble::api::default_observers(scene, out, on_progress),
                _ => Vec::new(),
            };
            tumble::api::run_decomposed(scene, out, options, comm, observers)
        }
        #[cfg(not(feature = "mpi"))]
        tumble::api::run_with(scene, out, options, on_progress)
    }

    #[cfg(feature = "mpi")]
    fn communicator(&self) -> tumble::api::parallel::MpiRanks {
        tumble::api::parallel::MpiRanks::world()
    }

    /// Runs `scene` for `steps` steps split across the launched ranks and has rank 0 write
    /// every particle's final state to `out` (see [`check_ranks`]).
    pub fn check(
        &self,
        scene: tumble::api::Scene,
        steps: u64,
        threads: usize,
        fixed_cuts: bool,
        out: &Path,
    ) -> ExitCode {
        #[cfg(feature = "mpi")]
        let comm = self.communicator();
        #[cfg(not(feature = "mpi"))]
        let comm = tumble::api::parallel::Single;
        check_ranks(comm, scene, steps, threads, fixed_cuts, out)
    }
}

/// `tumble check-ranks`: `scene` run for `steps` steps on the ranks of `comm`, each with
/// `threads` threads; rank 0 writes to `out`, in ascending id, every particle's position,
/// velocity and angular velocity, then each wall's force and moment, every number in the
/// shortest form that reads back to the same bits. The file is the same for any number of
/// ranks and threads (docs/parallel.md).
pub fn check_ranks<C: Communicator>(
    comm: C,
    scene: tumble::api::Scene,
    steps: u64,
    threads: usize,
    fixed_cuts: bool,
    out: &Path,
) -> ExitCode {
    let (rank, size) = (comm.rank(), comm.size());
    let failed = |what: &str, e: &dyn std::fmt::Display| {
        eprintln!("error: rank {rank}: {what}: {e}");
        ExitCode::from(1)
    };
    let mut sim = match scene.simulation() {
        Ok(s) => s,
        Err(e) => return failed("building the simulation", &e),
    };
    if let Err(e) = sim.set_threads(threads) {
        return failed("starting threads", &e);
    }
    let mut d = match Decomposed::new(sim, comm) {
        Ok(d) => d,
        Err(e) => return failed("splitting the case", &e),
    };
    if fixed_cuts {
        d.set_imbalance_limit(f64::INFINITY);
    }
    let clock = std::time::Instant::now();
    for _ in 0..steps {
        if let Err(e) = d.step() {
            return failed("stepping", &e);
        }
    }
    let seconds = clock.elapsed().as_secs_f64();
    let (owned, ghosts, sent) = d.halo();
    let t = d.traffic();
    // One write, so that the ranks' lines do not interleave.
    let line = format!(
        "check-ranks: rank {rank}: {owned} owned, {ghosts} ghosts, {sent} sent as ghosts \
         ({} bytes per force evaluation), {steps} steps in {seconds:.3} s; exchanges: \
         {:.3} s ({:.1} us per step, waits included), {} bytes sent ({:.0} per step), {} calls; \
         {} rebalancings\n",
        72 * sent,
        t.seconds,
        1e6 * t.seconds / steps.max(1) as f64,
        t.bytes,
        t.bytes as f64 / steps.max(1) as f64,
        t.calls,
        d.rebalances()
    );
    let _ = std::io::Write::write_all(&mut std::io::stderr(), line.as_bytes());
    let (lines, comm) = (owned_lines(&d), d.communicator());
    let mut outgoing = vec![Vec::new(); size];
    outgoing[0] = lines.into_bytes();
    let incoming = comm.all_to_all(outgoing);
    if rank != 0 {
        return ExitCode::SUCCESS;
    }
    let mut rows: Vec<(u64, String)> = incoming
        .iter()
        .flat_map(|b| {
            String::from_utf8_lossy(b)
                .into_owned()
                .lines()
                .map(String::from)
                .collect::<Vec<_>>()
        })
        .filter_map(|l| Some((l.split(',').next()?.parse().ok()?, l)))
        .collect();
    rows.sort_by_key(|r| r.0);
    let mut text = String::from("id,x,y,z,vx,vy,vz,wx,wy,wz\n");
    rows.iter().for_each(|(_, l)| {
        text.push_str(l);
        text.push('\n');
    });
    text.push_str("wall,fx,fy,fz,mx,my,mz\n");
    for (w, l) in d.simulation().wall_loads().iter().enumerate() {
        let (f, m) = (l.force, l.moment);
        let _ = writeln!(text, "{w},{},{},{},{},{},{}", f.x, f.y, f.z, m.x, m.y, m.z);
    }
    if let Err(e) = std::fs::write(out, text) {
        return failed(&format!("writing {}", out.display()), &e);
    }
    eprintln!(
        "check-ranks: {} particles after {steps} steps on {size} rank(s) -> {}",
        rows.len(),
        out.display()
    );
    ExitCode::SUCCESS
}

/// One line per particle this rank owns: id, position, velocity, angular velocity.
fn owned_lines<C: Communicator>(d: &Decomposed<C>) -> String {
    let p = d.simulation().particles();
    let mut text = String::new();
    for i in (0..p.len()).filter(|&i| d.owns(i)) {
        let (x, v, w) = (p.position[i], p.velocity[i], p.angular_velocity[i]);
        let _ = writeln!(
            text,
            "{},{},{},{},{},{},{},{},{},{}",
            p.id[i], x.x, x.y, x.z, v.x, v.y, v.z, w.x, w.y, w.z
        );
    }
    text
}
