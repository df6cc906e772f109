"""Racket model: the model file's schema (file, replicas), its checks, physical properties and show."""
