"""Paper 003: passivity and output injection for rigid and elastic-joint robots."""
