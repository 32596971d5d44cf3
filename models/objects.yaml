# YCB-like object catalog: true sizes (m) and masses (kg).
# shape: box (size = x, y, z) | cylinder (size = d, d, h) | sphere (size = d, d, d).
# Every kind fits a parallel gripper opening 0.10 m: its smaller horizontal
# dimension (or diameter) is <= 0.09 m. Boxes stand on their largest stable face.
categories: [drinkware, kitchenware, food, fruit, cleaning, electronics, toys, stationery,
             toiletries, textiles]
kinds:
  # --- drinkware
  - {kind: mug, name: mug, category: drinkware, shape: cylinder, size: [0.08, 0.08, 0.10], mass: 0.30, color: [0.85, 0.15, 0.15, 1]}
  - {kind: water_bottle, name: water bottle, category: drinkware, shape: cylinder, size: [0.07, 0.07, 0.22], mass: 0.52, color: [0.55, 0.75, 0.95, 1]}
  - {kind: wine_glass, name: wine glass, category: drinkware, shape: cylinder, size: [0.075, 0.075, 0.17], mass: 0.15, color: [0.85, 0.9, 0.95, 1]}
  - {kind: tumbler, name: tumbler, category: drinkware, shape: cylinder, size: [0.07, 0.07, 0.12], mass: 0.22, color: [0.7, 0.85, 0.9, 1]}
  - {kind: thermos, name: thermos, category: drinkware, shape: cylinder, size: [0.075, 0.075, 0.25], mass: 0.45, color: [0.3, 0.3, 0.35, 1]}
  # --- kitchenware
  - {kind: bowl, name: bowl, category: kitchenware, shape: cylinder, size: [0.09, 0.09, 0.055], mass: 0.18, color: [0.95, 0.95, 0.9, 1]}
  - {kind: plate, name: small plate, category: kitchenware, shape: cylinder, size: [0.09, 0.09, 0.025], mass: 0.16, color: [0.98, 0.98, 0.98, 1]}
  - {kind: spatula, name: spatula, category: kitchenware, shape: box, size: [0.06, 0.30, 0.03], mass: 0.10, color: [0.15, 0.15, 0.15, 1]}
  - {kind: pitcher, name: pitcher, category: kitchenware, shape: cylinder, size: [0.09, 0.09, 0.20], mass: 0.40, color: [0.4, 0.6, 0.9, 1]}
  - {kind: salt_shaker, name: salt shaker, category: kitchenware, shape: cylinder, size: [0.045, 0.045, 0.09], mass: 0.12, color: [0.95, 0.95, 0.95, 1]}
  # --- food boxes, cans and bottles
  - {kind: cracker_box, name: cracker box, category: food, shape: box, size: [0.06, 0.16, 0.21], mass: 0.41, color: [0.85, 0.2, 0.15, 1]}
  - {kind: sugar_box, name: sugar box, category: food, shape: box, size: [0.038, 0.089, 0.175], mass: 0.51, color: [0.95, 0.9, 0.4, 1]}
  - {kind: tomato_soup_can, name: tomato soup can, category: food, shape: cylinder, size: [0.066, 0.066, 0.101], mass: 0.35, color: [0.8, 0.1, 0.1, 1]}
  - {kind: mustard_bottle, name: mustard bottle, category: food, shape: box, size: [0.058, 0.095, 0.19], mass: 0.60, color: [0.95, 0.85, 0.1, 1]}
  - {kind: tuna_can, name: tuna can, category: food, shape: cylinder, size: [0.085, 0.085, 0.033], mass: 0.17, color: [0.3, 0.4, 0.7, 1]}
  - {kind: cereal_box, name: cereal box, category: food, shape: box, size: [0.07, 0.19, 0.27], mass: 0.50, color: [0.95, 0.6, 0.15, 1]}
  - {kind: tea_box, name: tea box, category: food, shape: box, size: [0.065, 0.13, 0.075], mass: 0.10, color: [0.3, 0.6, 0.3, 1]}
  - {kind: coffee_can, name: coffee can, category: food, shape: cylinder, size: [0.088, 0.088, 0.14], mass: 0.41, color: [0.2, 0.3, 0.6, 1]}
  - {kind: gelatin_box, name: gelatin box, category: food, shape: box, size: [0.028, 0.085, 0.073], mass: 0.10, color: [0.8, 0.2, 0.4, 1]}
  - {kind: chips_can, name: chips can, category: food, shape: cylinder, size: [0.075, 0.075, 0.25], mass: 0.21, color: [0.9, 0.3, 0.1, 1]}
  # --- fruit
  - {kind: banana, name: banana, category: fruit, shape: box, size: [0.04, 0.19, 0.04], mass: 0.07, color: [0.95, 0.85, 0.2, 1]}
  - {kind: apple, name: apple, category: fruit, shape: sphere, size: [0.075, 0.075, 0.075], mass: 0.15, color: [0.8, 0.1, 0.1, 1]}
  - {kind: orange, name: orange, category: fruit, shape: sphere, size: [0.073, 0.073, 0.073], mass: 0.14, color: [1.0, 0.55, 0.0, 1]}
  - {kind: lemon, name: lemon, category: fruit, shape: sphere, size: [0.06, 0.06, 0.06], mass: 0.10, color: [1.0, 0.95, 0.3, 1]}
  - {kind: pear, name: pear, category: fruit, shape: sphere, size: [0.07, 0.07, 0.07], mass: 0.17, color: [0.7, 0.85, 0.3, 1]}
  # --- cleaning
  - {kind: bleach_cleanser, name: bleach cleanser, category: cleaning, shape: box, size: [0.065, 0.098, 0.25], mass: 1.13, color: [0.9, 0.9, 0.95, 1]}
  - {kind: sponge, name: sponge, category: cleaning, shape: box, size: [0.07, 0.11, 0.03], mass: 0.02, color: [0.9, 0.8, 0.2, 1]}
  - {kind: spray_bottle, name: spray bottle, category: cleaning, shape: box, size: [0.07, 0.10, 0.25], mass: 0.60, color: [0.2, 0.6, 0.9, 1]}
  - {kind: dish_soap, name: dish soap, category: cleaning, shape: box, size: [0.05, 0.08, 0.20], mass: 0.50, color: [0.3, 0.8, 0.4, 1]}
  - {kind: scrub_brush, name: scrub brush, category: cleaning, shape: box, size: [0.06, 0.16, 0.05], mass: 0.10, color: [0.6, 0.4, 0.2, 1]}
  # --- electronics
  - {kind: tv_remote, name: tv remote, category: electronics, shape: box, size: [0.05, 0.18, 0.025], mass: 0.12, color: [0.1, 0.1, 0.1, 1]}
  - {kind: phone, name: phone, category: electronics, shape: box, size: [0.075, 0.15, 0.01], mass: 0.17, color: [0.15, 0.15, 0.2, 1]}
  - {kind: game_controller, name: game controller, category: electronics, shape: box, size: [0.085, 0.15, 0.055], mass: 0.22, color: [0.2, 0.2, 0.25, 1]}
  - {kind: power_bank, name: power bank, category: electronics, shape: box, size: [0.07, 0.14, 0.025], mass: 0.25, color: [0.85, 0.85, 0.85, 1]}
  - {kind: speaker, name: bluetooth speaker, category: electronics, shape: cylinder, size: [0.08, 0.08, 0.18], mass: 0.55, color: [0.25, 0.3, 0.4, 1]}
  # --- toys
  - {kind: toy_block, name: toy block, category: toys, shape: box, size: [0.05, 0.05, 0.05], mass: 0.05, color: [0.2, 0.4, 0.9, 1]}
  - {kind: rubiks_cube, name: rubik's cube, category: toys, shape: box, size: [0.057, 0.057, 0.057], mass: 0.10, color: [0.9, 0.9, 0.2, 1]}
  - {kind: toy_car, name: toy car, category: toys, shape: box, size: [0.05, 0.11, 0.045], mass: 0.08, color: [0.9, 0.1, 0.1, 1]}
  - {kind: plush_toy, name: plush bear, category: toys, shape: box, size: [0.08, 0.10, 0.15], mass: 0.15, color: [0.65, 0.45, 0.3, 1]}
  - {kind: tennis_ball, name: tennis ball, category: toys, shape: sphere, size: [0.065, 0.065, 0.065], mass: 0.06, color: [0.8, 0.95, 0.2, 1]}
  # --- books and stationery
  - {kind: book, name: book, category: stationery, shape: box, size: [0.05, 0.15, 0.21], mass: 0.45, color: [0.2, 0.3, 0.6, 1]}
  - {kind: notebook, name: pocket notebook, category: stationery, shape: box, size: [0.09, 0.14, 0.015], mass: 0.09, color: [0.1, 0.1, 0.1, 1]}
  - {kind: pen_cup, name: pen cup, category: stationery, shape: cylinder, size: [0.075, 0.075, 0.10], mass: 0.15, color: [0.3, 0.3, 0.3, 1]}
  - {kind: marker, name: marker, category: stationery, shape: box, size: [0.02, 0.13, 0.02], mass: 0.015, color: [0.1, 0.2, 0.8, 1]}
  - {kind: stapler, name: stapler, category: stationery, shape: box, size: [0.04, 0.15, 0.06], mass: 0.25, color: [0.2, 0.2, 0.2, 1]}
  # --- toiletries
  - {kind: toothpaste, name: toothpaste, category: toiletries, shape: box, size: [0.045, 0.19, 0.04], mass: 0.13, color: [0.95, 0.95, 1.0, 1]}
  - {kind: shampoo, name: shampoo bottle, category: toiletries, shape: box, size: [0.05, 0.08, 0.20], mass: 0.40, color: [0.5, 0.3, 0.7, 1]}
  - {kind: soap_bar, name: soap bar, category: toiletries, shape: box, size: [0.055, 0.09, 0.03], mass: 0.12, color: [0.95, 0.85, 0.9, 1]}
  - {kind: toothbrush_cup, name: toothbrush cup, category: toiletries, shape: cylinder, size: [0.07, 0.07, 0.11], mass: 0.20, color: [0.4, 0.8, 0.8, 1]}
  - {kind: lotion, name: lotion bottle, category: toiletries, shape: cylinder, size: [0.06, 0.06, 0.17], mass: 0.30, color: [0.95, 0.9, 0.8, 1]}
  - {kind: tissue_box, name: tissue box, category: toiletries, shape: box, size: [0.09, 0.12, 0.10], mass: 0.10, color: [0.9, 0.95, 1.0, 1]}
  - {kind: pill_bottle, name: pill bottle, category: toiletries, shape: cylinder, size: [0.045, 0.045, 0.085], mass: 0.06, color: [0.95, 0.6, 0.2, 1]}
  # --- textiles
  - {kind: towel, name: folded towel, category: textiles, shape: box, size: [0.085, 0.16, 0.06], mass: 0.15, color: [0.95, 0.95, 0.95, 1]}
  - {kind: socks, name: rolled socks, category: textiles, shape: box, size: [0.07, 0.10, 0.05], mass: 0.06, color: [0.3, 0.3, 0.3, 1]}
  - {kind: napkin, name: folded napkin, category: textiles, shape: box, size: [0.08, 0.12, 0.02], mass: 0.03, color: [0.9, 0.85, 0.7, 1]}
