//! Joint friction (in progress)
