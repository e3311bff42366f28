"""Seat parts of seatmodel: geometry, contact and the FE foam backrest (MJCF builders)."""
