"""triangulate: see ARCHITECTURE.md (work in progress)."""
