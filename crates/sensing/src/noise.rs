//! A camera noise model after ROBOT-LANGUAGES.md §8 (ArUco at 1 m): noise, flips, dropouts.
