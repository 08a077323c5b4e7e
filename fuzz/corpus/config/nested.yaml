epochs=5
epochs: 100
learning_rate: 0.5
world: arena
net:
  hidden: [10, 5]
  trainer: {algorithm: rprop, max_epochs: 20}
