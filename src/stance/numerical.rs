//! Numerical stance.
pub struct NumericalStance;
