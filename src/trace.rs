//! CPU ray casting (work in progress).
