// Placeholder until the semantic sensor lands.
