//! Kinematic scripted scenes: noisy demonstrations for tests and examples.
