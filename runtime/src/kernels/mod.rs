//! `no_std` control kernels shared by the interpreter and by generated controllers.
//!
//! Every kernel is a pure function or a small `Copy` state machine over `f64`: no allocation,
//! no panics, bounded loops. The interpreter and generated code call the same kernels in the
//! same order, which is what makes their outputs bit-identical.

pub mod reference;
