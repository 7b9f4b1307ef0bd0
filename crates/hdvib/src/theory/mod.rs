//! The paper's theory of the spectrum (docs/model.md §6, paper Sec. 4.3, Eq. 33-43): line spectra and
//! their convolutions.
//!
//! - [`spectra`]: the spectra Kfc, E, Xe, F1, Kwfy, F2, F3 of a model ([`crate::Model::theory`]),
//!   from the coefficients the simulator uses (the paper's Fig. 10-11);
//! - [`predict`]: the theory weighted by the model's dynamics: the first-order lines
//!   ([`crate::Model::first_order_lines`]) and the exact periodic steady state by harmonic
//!   balance ([`crate::Model::steady_state`]).
//!
//! The algebra of line spectra (`Σ c·exp(j2π f t)`, their origins `n·fn + b·fc`, products,
//! sums, merging, and the names of lines in the feature families) is [`crate::lines`].

pub mod predict;
pub mod spectra;
