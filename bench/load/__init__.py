"""Load and soak: many clients at once, and a long detection stream with memory watched."""
