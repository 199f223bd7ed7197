//! Layer 3: primitive scripts with numbers, KUKA KRL output, and verification by simulated execution.
