# Named places of the Willow Garage map at 0.05 m/px (willow-full-0.05, origin [0, 0, 0]).
# The regions of willow-full.regions.yaml moved by (-0.05, -3.40) m: this image covers the same
# building with its lower edge 3.4 m higher; the shift is the one that best overlays free space
# (whole-map overlap at 0.1 m steps, then the corridors at 0.05 m steps). Illustrative names.
regions:
  - name: kitchen
    aliases: [cafeteria]
    polygon: [[9.75, 22.60], [19.35, 22.60], [19.35, 31.00], [9.75, 31.00]]
  - name: lobby
    aliases: [atrium]
    polygon: [[36.25, 23.40], [46.35, 23.40], [46.35, 30.90], [36.25, 30.90]]
  - name: robot lab
    aliases: [lab]
    polygon: [[36.55, 8.80], [49.35, 8.80], [49.35, 16.40], [36.55, 16.40]]
  - name: west lab
    polygon: [[3.35, 12.20], [14.55, 12.20], [14.55, 16.20], [3.35, 16.20]]
  - name: server room
    polygon: [[45.55, 43.60], [50.95, 43.60], [50.95, 46.00], [45.55, 46.00]]
  - name: south corridor
    polygon: [[19.45, 5.60], [34.25, 5.60], [34.25, 6.75], [19.45, 6.75]]
  - name: west corridor
    polygon: [[16.05, 7.00], [19.25, 7.00], [19.25, 16.60], [16.05, 16.60]]
  - name: north corridor
    polygon: [[19.45, 16.65], [34.45, 16.65], [34.45, 18.35], [19.45, 18.35]]
  - name: east corridor
    polygon: [[34.80, 8.50], [36.10, 8.50], [36.10, 16.60], [34.80, 16.60]]
  - name: north hallway
    polygon: [[20.45, 41.35], [44.95, 41.35], [44.95, 42.15], [20.45, 42.15]]
