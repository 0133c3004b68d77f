"""verify: see ARCHITECTURE.md (work in progress)."""
