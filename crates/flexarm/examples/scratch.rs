#[path = "../tests/common/mod.rs"]
mod common;
use common::*;
use flexarm::impulse::*;
fn main() {
    let mut rng = Rng::new(5);
    let mut worst = vec![0.0f64; 41];
    for _ in 0..3000 {
        let mut p = random_problem(&mut rng, Impulses::None);
        p.event.contact = Contact::Collision {
            restitution: 1.0,
            tangential: Tangential::Stick,
        };
        for n in 1..=40 {
            let o = solve_fe(&p, n).unwrap().outcome;
            let g = (o.energy_after - o.energy_before) / o.energy_before;
            if g > worst[n] {
                worst[n] = g;
            }
        }
    }
    for n in 1..=40 {
        if n < 8 || n % 8 == 0 {
            println!("{n} {:.3e}", worst[n]);
        }
    }
}
