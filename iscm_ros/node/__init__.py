"""The rclpy shell: the node, its start-up and executor, publishing, diagnostics, markers."""
