//! Speed of the impulsive solvers.
//!
//! * `continuous` — the closed form (the baseline unit for ratios);
//! * `fe_banded/N` — the production FE solve (banded Cholesky + refinement), O(N);
//! * `fe_dense_relative/N` — the paper's formulation: the (2N+1)² arrow-shaped mass
//!   matrix in relative coordinates, solved densely (O(N³)), for comparison.
//!
//! Run: `cargo bench -p flexarm --bench impulse`.

use divan::Bencher;
use flexarm::beam::Mesh;
use flexarm::impulse::{ImpulseProblem, solve_continuous, solve_fe};

fn main() {
    divan::main();
}

#[divan::bench]
fn continuous(b: Bencher) {
    let p = ImpulseProblem::paper();
    b.bench(|| {
        solve_continuous(divan::black_box(&p))
            .unwrap()
            .outcome
            .tip_rate
    });
}

#[divan::bench(args = [10, 100, 1_000, 10_000, 100_000, 1_000_000], sample_count = 10)]
fn fe_banded(b: Bencher, n: usize) {
    let p = ImpulseProblem::paper();
    b.bench(|| solve_fe(divan::black_box(&p), n).unwrap().outcome.tip_rate);
}

#[divan::bench(args = [10, 20, 40, 80, 160], sample_count = 10)]
fn fe_dense_relative(b: Bencher, n: usize) {
    let p = ImpulseProblem::paper();
    b.bench(|| dense_relative_capture(divan::black_box(&p), n));
}

/// The paper's relative-coordinate FE capture, assembled and solved densely.
fn dense_relative_capture(p: &ImpulseProblem, elements: usize) -> f64 {
    let mesh = Mesh::new(p.arm.length, elements);
    let dofs = mesh.dofs();
    let mut m_abs = mesh.mass_matrix(p.arm.linear_density);
    m_abs.add(0, 0, p.arm.hub_inertia);
    m_abs.add(mesh.tip(), mesh.tip(), p.arm.tip_mass);
    // Columns of T (relative → absolute).
    let t: Vec<Vec<f64>> = (0..dofs)
        .map(|j| {
            let mut e = vec![0.0; dofs];
            e[j] = 1.0;
            mesh.relative_to_absolute(&e)
        })
        .collect();
    let mut a = vec![vec![0.0; dofs + 1]; dofs];
    let mob = p.object.mass().unwrap();
    let l = p.arm.length;
    for i in 0..dofs {
        for j in 0..dofs {
            a[i][j] = m_abs.bilinear(&t[i], &t[j]);
        }
    }
    let tip = mesh.tip();
    let g = |i: usize| {
        if i == 0 {
            l
        } else if i == tip {
            1.0
        } else {
            0.0
        }
    };
    for i in 0..dofs {
        for j in 0..dofs {
            a[i][j] += mob * g(i) * g(j);
        }
        a[i][dofs] = mob * p.object.velocity[1] * g(i);
    }
    for k in 0..dofs {
        let piv = (k..dofs)
            .max_by(|&x, &y| a[x][k].abs().total_cmp(&a[y][k].abs()))
            .unwrap();
        a.swap(k, piv);
        for i in k + 1..dofs {
            let f = a[i][k] / a[k][k];
            for j in k..=dofs {
                a[i][j] -= f * a[k][j];
            }
        }
    }
    let mut x = vec![0.0; dofs];
    for i in (0..dofs).rev() {
        let s: f64 = (i + 1..dofs).map(|j| a[i][j] * x[j]).sum();
        x[i] = (a[i][dofs] - s) / a[i][i];
    }
    x[tip]
}
