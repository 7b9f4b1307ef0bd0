//! The paper's theory of the spectrum (MODEL.md §6, paper Sec. 4.3, Eq. 33-43): line spectra and
//! their convolutions.
//!
//! - [`lines`]: line spectra (`Σ c·exp(j2π f t)`), their origins `n·fn + b·fc`, products
//!   (convolutions), sums, merging, and the names of lines in the feature families;
//! - [`spectra`]: the spectra Kfc, E, Xe, F1, Kwfy, F2, F3 of a config, from the coefficients the
//!   simulator uses (the paper's Fig. 10-11);
//! - [`predict`]: the theory weighted by the model's dynamics.

pub mod lines;
pub mod predict;
pub mod spectra;
