//! Spectral analysis of sampled signals (pure: no I/O). Work in progress towards issue 4.
