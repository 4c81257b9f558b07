//! The multimachine power-system plant, eqs. (1)–(13).
