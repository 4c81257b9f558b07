//! The generated controllers in the plant: designs from the design files, wired to the plant adapters.
