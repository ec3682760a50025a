"""The built-in models, written as a researcher writes a model file."""
