"""Reading and writing a laboratory's recordings: OpenSim and C3D readers, writers, laboratory frames and settings, anthropometric tables, and `grfdist inspect`."""
