//! Mesh loaders (placeholder, being written).
