use flexarm::dynamics::*;
use flexarm::scenario::Scenario;
fn main() {
    let sc = Scenario::paper();
    let t0 = std::time::Instant::now();
    let run = simulate(&sc.problem, sc.elements, &sc.motion, &mut |_| {}).unwrap();
    println!("{:?}", t0.elapsed());
    println!("{:#?}", run.summary);
    for s in run.samples.iter().step_by(250) {
        println!(
            "{:.3} q1 {:.5} q1d {:.5} q6 {:.5} E {:.5} H {:.5} fr {:.4} stuck {} M {:.3} eb {:.2e} hb {:.2e}",
            s.t,
            s.joint_angle,
            s.joint_rate,
            s.tip_deflection,
            s.kinetic_energy + s.strain_energy,
            s.angular_momentum,
            s.friction_torque,
            s.stuck,
            s.root_moment,
            s.energy_balance,
            s.momentum_balance
        );
    }
}
