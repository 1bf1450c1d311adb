"""inverse stage."""
