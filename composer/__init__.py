"""Tasks made of primitives, the thesis's transfer tests, and Rerun recordings of every run."""
