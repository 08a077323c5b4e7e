net.hidden=[3]
seeds: 3
threads: 2
