model: m.imp
sites: [a, b
sensors: []
