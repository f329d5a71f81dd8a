//! Modal analysis (placeholder).
