//! GPU stencil vs CPU truth (work in progress).
