"""fuzz: see ARCHITECTURE.md (work in progress)."""
