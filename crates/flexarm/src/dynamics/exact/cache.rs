//! The decompositions of the joint modes, shared between runs in one process (a sweep
//! over the object's velocity, say, decomposes the same arm at every point).
//!
//! An entry is found by the exact inputs it is computed from — the arm's parameters as the
//! equations of motion hold them (bit patterns of length, linear density, flexural
//! rigidity, hub inertia, tip mass during the motion), the elements, the kinetic-energy
//! model, the kept modes — and by its *recipe*: which basis, or which solution from which
//! hub law and Rayleigh coefficients, and for the second slip direction the law it was
//! derived from ([`super::modal::ModeSolution::with_torque`]). A run therefore gets the very
//! object, bit for bit, that it would have computed itself: the cache changes no result.
//! The computation runs outside the lock (two threads missing the same entry both compute
//! it and get identical values). Memory is bounded: least recently used entries are
//! dropped beyond [`CACHE_BYTES`].

use super::ExactError;
use super::modal::{Basis, HubLaw, ModeSolution};
use crate::dynamics::equations::{ArmEquations, Model};
use std::sync::{Arc, Mutex};

/// The cache's memory budget, bytes (estimated from the entries' array lengths).
pub const CACHE_BYTES: usize = 64 << 20;

/// What determines the arm's matrices and bases.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct ArmKey {
    bits: [u64; 5],
    elements: usize,
    model: Model,
    modes: Option<usize>,
}

impl ArmKey {
    pub fn of(eq: &ArmEquations, modes: Option<usize>) -> Self {
        let mesh = eq.mesh();
        Self {
            bits: [
                mesh.length.to_bits(),
                eq.linear_density().to_bits(),
                eq.flexural_rigidity().to_bits(),
                eq.hub_inertia().to_bits(),
                eq.tip_mass().to_bits(),
            ],
            elements: mesh.elements,
            model: eq.model(),
            modes,
        }
    }
}

/// How an entry is computed from the arm.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Recipe {
    FreeBasis,
    LockedBasis,
    /// [`ModeSolution::locked`] with (α, β).
    Locked([u64; 2]),
    /// [`ModeSolution::moving`] with the law (τ0, k_p, c_j) and (α, β).
    Moving([u64; 5]),
    /// `Moving` of the same key, then [`ModeSolution::with_torque`] of this torque.
    Retorqued([u64; 5], u64),
}

impl Recipe {
    pub fn moving(law: HubLaw, alpha: f64, beta: f64) -> Self {
        Recipe::Moving(moving_bits(law, alpha, beta))
    }
    pub fn retorqued(law: HubLaw, alpha: f64, beta: f64, torque: f64) -> Self {
        Recipe::Retorqued(moving_bits(law, alpha, beta), torque.to_bits())
    }
    pub fn locked(alpha: f64, beta: f64) -> Self {
        Recipe::Locked([alpha.to_bits(), beta.to_bits()])
    }
}

fn moving_bits(law: HubLaw, alpha: f64, beta: f64) -> [u64; 5] {
    [
        law.torque.to_bits(),
        law.stiffness.to_bits(),
        law.damping.to_bits(),
        alpha.to_bits(),
        beta.to_bits(),
    ]
}

#[derive(Clone)]
enum Value {
    Basis(Arc<Basis>),
    Solution(Arc<ModeSolution>),
}

struct Entry {
    arm: ArmKey,
    recipe: Recipe,
    value: Value,
    bytes: usize,
    used: u64,
}

struct Cache {
    entries: Vec<Entry>,
    bytes: usize,
    clock: u64,
}

static CACHE: Mutex<Cache> = Mutex::new(Cache {
    entries: Vec::new(),
    bytes: 0,
    clock: 0,
});

fn with_cache<R>(f: impl FnOnce(&mut Cache) -> R) -> R {
    f(&mut CACHE.lock().unwrap_or_else(|e| e.into_inner()))
}

impl Cache {
    fn find(&mut self, arm: &ArmKey, recipe: Recipe) -> Option<Value> {
        self.clock += 1;
        let now = self.clock;
        self.entries
            .iter_mut()
            .find(|e| e.recipe == recipe && e.arm == *arm)
            .map(|e| {
                e.used = now;
                e.value.clone()
            })
    }

    fn insert(&mut self, arm: ArmKey, recipe: Recipe, value: Value, bytes: usize) -> Value {
        if let Some(v) = self.find(&arm, recipe) {
            return v; // computed meanwhile by another thread: the same bits
        }
        if bytes > CACHE_BYTES {
            return value;
        }
        while self.bytes + bytes > CACHE_BYTES && !self.entries.is_empty() {
            let oldest = (0..self.entries.len())
                .min_by_key(|&i| self.entries[i].used)
                .expect("not empty");
            self.bytes -= self.entries.swap_remove(oldest).bytes;
        }
        self.bytes += bytes;
        self.entries.push(Entry {
            arm,
            recipe,
            value: value.clone(),
            bytes,
            used: self.clock,
        });
        value
    }
}

/// The basis of `recipe` ([`Recipe::FreeBasis`] or [`Recipe::LockedBasis`]), built by
/// `build` unless cached.
pub(super) fn basis(
    arm: ArmKey,
    recipe: Recipe,
    build: impl FnOnce() -> Result<Basis, ExactError>,
) -> Result<Arc<Basis>, ExactError> {
    if let Some(Value::Basis(b)) = with_cache(|c| c.find(&arm, recipe)) {
        return Ok(b);
    }
    let b = Arc::new(build()?);
    let bytes = b.bytes();
    match with_cache(|c| c.insert(arm, recipe, Value::Basis(b.clone()), bytes)) {
        Value::Basis(b) => Ok(b),
        Value::Solution(_) => Ok(b),
    }
}

/// The solution of `recipe`, built by `build` unless cached.
pub(super) fn solution(
    arm: ArmKey,
    recipe: Recipe,
    build: impl FnOnce() -> Result<ModeSolution, ExactError>,
) -> Result<Arc<ModeSolution>, ExactError> {
    if let Some(Value::Solution(s)) = with_cache(|c| c.find(&arm, recipe)) {
        return Ok(s);
    }
    let s = Arc::new(build()?);
    let bytes = s.bytes();
    match with_cache(|c| c.insert(arm, recipe, Value::Solution(s.clone()), bytes)) {
        Value::Solution(s) => Ok(s),
        Value::Basis(_) => Ok(s),
    }
}

/// Empties the cache of decompositions shared between runs of the exact propagator (for
/// cold-start measurements; results never depend on it).
pub fn clear_decomposition_cache() {
    with_cache(|c| {
        c.entries.clear();
        c.bytes = 0;
    });
}

/// Entries and estimated bytes held.
pub fn decomposition_cache_size() -> (usize, usize) {
    with_cache(|c| (c.entries.len(), c.bytes))
}
