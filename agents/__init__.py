"""Reinforcement-learning agents trained with Stable-Baselines3 on the gear_env environments."""
