//! Figures in the layout of the paper's Figs 2–6.
