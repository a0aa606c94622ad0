# expect: coupling.drag.gidaspow.blend
# expect: applies only when coupling.drag.model is 'gidaspow' (it is 'ergun')
coupling:
  drag:
    model: ergun
    gidaspow: {blend: 1}
