name: &n a
fusion: {plugin: *n}
extra: [1, {a: b}]
