"""cogmap: cognitive maps from multimodal predictive learning."""
