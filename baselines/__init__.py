"""Classical controllers (passive, PID, LQR, semi-active laws) and the benchmark that ranks them."""
