use flexarm::impulse::*;
fn main() {
    let p = ImpulseProblem::paper();
    for n in [5, 10, 15, 20, 40, 100, 1000, 100000] {
        let s = solve_fe(&p, n).unwrap();
        println!(
            "{n} {:.12e} {:.12e} E {:.6e} {:.6e} H {:.3e} {:.3e} R {:?}",
            s.outcome.joint_rate,
            s.outcome.tip_rate,
            s.outcome.energy_before,
            s.outcome.energy_after,
            s.outcome.angular_momentum_before,
            s.outcome.angular_momentum_after,
            s.outcome.joint_reaction_impulse
        );
    }
}
