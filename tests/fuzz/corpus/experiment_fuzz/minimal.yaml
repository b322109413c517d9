name: m
sequences: [synthetic:straight]
variants: [b.yaml]
