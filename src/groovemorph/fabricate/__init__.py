"""fabricate stage."""
