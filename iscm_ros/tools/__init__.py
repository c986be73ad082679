"""Command-line tools: sweep and figures, URDF, monitor, benchmark."""
