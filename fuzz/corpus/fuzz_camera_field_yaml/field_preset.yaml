preset: spl
letters: {A: 9.0}
