# placeholder: owned by the analysis helper
