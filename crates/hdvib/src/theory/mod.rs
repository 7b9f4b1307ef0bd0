//! The paper's theory of the spectrum (MODEL.md §6, paper Sec. 4.3): line spectra and their
//! convolutions. (Being written.)

pub mod predict;
