use flexarm::dynamics::*;
use flexarm::scenario::Scenario;
fn main() {
    let mut sc = Scenario::from_path(std::path::Path::new("scenarios/kane-spin-up.toml")).unwrap();
    sc.motion.settings.duration = std::env::args().nth(1).unwrap().parse().unwrap();
    for model in [Model::Paper] {
        sc.motion.settings.model = model;
        let t0 = std::time::Instant::now();
        let mut last = 0.0;
        let run = simulate(&sc.problem, sc.elements, &sc.motion, &mut |t| {
            if t - last > 0.5 {
                eprintln!("t={t:.3} {:?}", t0.elapsed());
                last = t;
            }
        })
        .unwrap();
        let s = &run.summary;
        println!(
            "{model:?} {:?} steps {} rej {} ev {} peak {:.4} fail {:?} eb {:.2e} hb {:.2e}",
            t0.elapsed(),
            s.accepted_steps,
            s.rejected_steps,
            s.rhs_evaluations,
            s.peak_tip_deflection,
            s.failure,
            s.energy_balance_error,
            s.momentum_balance_error
        );
    }
}
