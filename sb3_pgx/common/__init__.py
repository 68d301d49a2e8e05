"""Math shared by several sb3-pgx algorithms (one concept per module)."""
