"""cohab_recognition: goal recognition and predicted plans of the humans (section 2.2)."""
