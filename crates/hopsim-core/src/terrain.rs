//! Uneven ground for multi-step runs: the change of the ground height at each touchdown,
//! relative to the ground of the previous stance (positive up), from a given profile or from a
//! reproducible pseudo-random sequence ([`SplitMix64`] and the Box-Muller transform, written
//! here so that a sequence never depends on a crate's version).

use serde::{Deserialize, Serialize};

/// The ground a run meets (dimensionless heights, units of `l0`).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Terrain {
    /// Flat ground.
    #[default]
    Flat,
    /// The ground height change at the first, second, ... touchdown, relative to the ground of
    /// the previous stance (the first relative to the ground under the start apex); flat after
    /// the last entry.
    Profile(Vec<f64>),
    /// Independent normal ground height changes of standard deviation `std` at every touchdown,
    /// from the seed `seed` (see [`RandomSteps`]).
    Random {
        /// Standard deviation (units of `l0`).
        std: f64,
        /// Seed of the generator.
        seed: u64,
    },
}

impl Terrain {
    /// The ground height changes at touchdown 1, 2, ... (an endless sequence).
    #[inline]
    pub fn changes(&self) -> GroundChanges<'_> {
        GroundChanges {
            terrain: self,
            index: 0,
            random: match self {
                Terrain::Random { std, seed } => Some(RandomSteps::new(*seed, *std)),
                _ => None,
            },
        }
    }

    /// Whether the ground is flat (no change at any touchdown).
    #[inline]
    pub fn is_flat(&self) -> bool {
        match self {
            Terrain::Flat => true,
            Terrain::Profile(p) => p.iter().all(|&d| d == 0.0),
            Terrain::Random { std, .. } => *std == 0.0,
        }
    }

    /// The same terrain in other units: every height multiplied by `scale`.
    #[inline]
    pub fn scaled(&self, scale: f64) -> Terrain {
        match self {
            Terrain::Flat => Terrain::Flat,
            Terrain::Profile(p) => Terrain::Profile(p.iter().map(|d| d * scale).collect()),
            Terrain::Random { std, seed } => Terrain::Random {
                std: std * scale,
                seed: *seed,
            },
        }
    }
}

/// The ground height changes of a [`Terrain`], touchdown by touchdown.
#[derive(Debug, Clone)]
pub struct GroundChanges<'a> {
    terrain: &'a Terrain,
    index: usize,
    random: Option<RandomSteps>,
}

impl Iterator for GroundChanges<'_> {
    type Item = f64;

    #[inline]
    fn next(&mut self) -> Option<f64> {
        let i = self.index;
        self.index += 1;
        Some(match self.terrain {
            Terrain::Flat => 0.0,
            Terrain::Profile(p) => p.get(i).copied().unwrap_or(0.0),
            Terrain::Random { .. } => self.random.as_mut().map_or(0.0, RandomSteps::next_step),
        })
    }
}

/// SplitMix64 (Steele, Lea & Flood 2014; the generator of Java's `SplittableRandom`): the state
/// advances by `0x9E3779B97F4A7C15`, the output is the state mixed by
/// `z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9; z = (z ^ (z >> 27)) * 0x94D049BB133111EB;
/// z ^ (z >> 31)` (wrapping arithmetic).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// The generator seeded with `seed`.
    #[inline]
    pub fn new(seed: u64) -> Self {
        Self { state: seed }
    }

    /// The next 64 random bits.
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A uniform number in `(0, 1]`: the top 53 bits plus one, times `2^-53`.
    #[inline]
    pub fn next_open01(&mut self) -> f64 {
        ((self.next_u64() >> 11) + 1) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

/// Normal ground height changes: Box-Muller on pairs of uniforms `u1, u2` in `(0, 1]` of
/// [`SplitMix64`]: `r = sqrt(-2 ln u1)`, the changes `std r cos(2 pi u2)` and then
/// `std r sin(2 pi u2)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RandomSteps {
    rng: SplitMix64,
    std: f64,
    spare: Option<f64>,
}

impl RandomSteps {
    /// The sequence of standard deviation `std` from `seed`.
    #[inline]
    pub fn new(seed: u64, std: f64) -> Self {
        Self {
            rng: SplitMix64::new(seed),
            std,
            spare: None,
        }
    }

    /// The next change.
    #[inline]
    pub fn next_step(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return self.std * z;
        }
        let u1 = self.rng.next_open01();
        let u2 = self.rng.next_open01();
        let r = (-2.0 * u1.ln()).sqrt();
        let phi = 2.0 * std::f64::consts::PI * u2;
        self.spare = Some(r * phi.sin());
        self.std * r * phi.cos()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix64_matches_the_reference_sequence() {
        // The reference implementation (Vigna's splitmix64.c) from seed 1234567.
        let mut g = SplitMix64::new(1234567);
        let want = [
            6457827717110365317u64,
            3203168211198807973,
            9817491932198370423,
            4593380528125082431,
            16408922859458223821,
        ];
        for w in want {
            assert_eq!(g.next_u64(), w);
        }
    }

    #[test]
    fn random_steps_are_reproducible_and_normal() {
        let t = Terrain::Random { std: 0.02, seed: 7 };
        let a: Vec<f64> = t.changes().take(20000).collect();
        let b: Vec<f64> = t.changes().take(20000).collect();
        assert_eq!(a, b);
        let n = a.len() as f64;
        let mean = a.iter().sum::<f64>() / n;
        let var = a.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
        // Standard errors: 0.02 / sqrt(n) = 1.4e-4 for the mean, about 1 % for the sd.
        assert!(mean.abs() < 6e-4, "mean {mean}");
        assert!((var.sqrt() - 0.02).abs() < 0.02 * 0.04, "sd {}", var.sqrt());
        // About 68.3 % within one sd.
        let within = a.iter().filter(|x| x.abs() < 0.02).count() as f64 / n;
        assert!((within - 0.6827).abs() < 0.015, "{within}");
        let other: Vec<f64> = Terrain::Random { std: 0.02, seed: 8 }
            .changes()
            .take(3)
            .collect();
        assert_ne!(other, a[..3]);
    }

    #[test]
    fn profiles_end_flat() {
        let t = Terrain::Profile(vec![0.1, -0.2]);
        assert_eq!(
            t.changes().take(4).collect::<Vec<_>>(),
            vec![0.1, -0.2, 0.0, 0.0]
        );
        assert!(!t.is_flat());
        assert!(Terrain::Profile(vec![0.0; 3]).is_flat());
        assert_eq!(t.scaled(2.0), Terrain::Profile(vec![0.2, -0.4]));
    }
}
