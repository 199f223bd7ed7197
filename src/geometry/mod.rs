//! The geometric reasoner of the paper (§2.3): free and blocked directions around an object.
