//! The coupled example (`examples/settling.rs`) against its known answers (issue 7): a toy
//! fluid solver drives tumble through the coupling trait.

#[path = "../examples/settling.rs"]
#[allow(dead_code)]
mod settling;

use settling::fluid::Drag;

#[test]
fn a_sphere_reaches_its_terminal_velocity() {
    for drag in [Drag::Stokes, Drag::SchillerNaumann] {
        for substeps in [10, 100] {
            let t = settling::single_sphere(drag, substeps);
            // The issue asks for 0.5%. The coupled scheme's steady state is exactly the
            // terminal speed (the drag there cancels weight minus buoyancy), reached to
            // e^-30 after 30 relaxation times.
            assert!(
                (t.speed - t.theory).abs() < 5e-3 * t.theory,
                "{drag:?}, every {substeps} steps: {} m/s, theory {} m/s",
                t.speed,
                t.theory
            );
            if drag == Drag::Stokes {
                // The transient: v = v_t (1 - exp(-t / tau)) for Stokes drag. Loads held over
                // a coupling step make it explicit Euler in dt_c, v_n = v_t (1 - (1 - h)^n)
                // with h = dt_c / tau, which lags by v_t e^-1 h / 2 at t = tau: first order.
                // The bound is twice that.
                let (time, speed) = t.early;
                let exact = t.theory * (1.0 - (-time / t.tau).exp());
                let h = substeps as f64 * settling::DEM_DT / t.tau;
                assert!(
                    (speed - exact).abs() < h * t.theory * (-1f64).exp(),
                    "every {substeps} steps: {speed} m/s at {time} s, exact {exact} m/s"
                );
            }
        }
    }
}

#[test]
fn a_bed_settles_the_same_whatever_the_coupling_step() {
    let seeds = [1, 2, 3, 4];
    let run = |substeps| -> Vec<settling::Bed> {
        seeds
            .iter()
            .map(|&s| settling::settling_bed(substeps, s))
            .collect()
    };
    let (fine, coarse) = (run(10), run(100));
    for bed in fine.iter().chain(&coarse) {
        assert_eq!(bed.particles, 120, "no bead lost");
        // Momentum: what the particles gained is what the fluid, the walls and gravity gave
        // them. Symplectic Euler kicks with each step's forces and pair forces cancel, so the
        // balance holds to round-off: 1e-9 of gravity's impulse over 60,000 steps.
        let given = bed.fluid_impulse + bed.wall_impulse + bed.gravity_impulse;
        let scale = bed.gravity_impulse.norm();
        assert!(
            (bed.momentum_change - given).norm() < 1e-9 * scale,
            "gained {:?}, given {given:?}",
            bed.momentum_change
        );
        // And the bed is settled: the floor carries its weight less buoyancy.
        assert!(bed.contacts_per_particle > 1.5, "{bed:?}");
    }
    // Contacts and bed height do not depend on the coupling step: the two means differ by
    // less than three standard errors of their difference, estimated from the spread over
    // the four fills (random insertions) at each coupling step.
    type Observable = fn(&settling::Bed) -> f64;
    let mean_and_error = |beds: &[settling::Bed], f: Observable| {
        let n = beds.len() as f64;
        let m = beds.iter().map(f).sum::<f64>() / n;
        let var = beds.iter().map(|b| (f(b) - m).powi(2)).sum::<f64>() / (n - 1.0);
        (m, var / n)
    };
    let observables: [(&str, Observable); 2] = [
        ("contacts per particle", |b| b.contacts_per_particle),
        ("mean height", |b| b.mean_height),
    ];
    for (name, f) in observables {
        let (a, va) = mean_and_error(&fine, f);
        let (b, vb) = mean_and_error(&coarse, f);
        assert!(
            (a - b).abs() < 3.0 * (va + vb).sqrt(),
            "{name}: {a} (every 10 steps) vs {b} (every 100), standard error {}",
            (va + vb).sqrt()
        );
    }
}
