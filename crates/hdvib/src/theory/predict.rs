//! Theory weighted by the model: first-order response lines and the periodic steady state.
//! (Being written.)
