//! The paper's test cases 1–5 (Section 5) as data.
