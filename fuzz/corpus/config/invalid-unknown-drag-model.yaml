# expect: unknown-drag-model.yaml:5: coupling.drag.model
# expect: unknown model 'gidaspw'; valid: schiller_naumann, ergun, wen_yu, gidaspow
coupling:
  drag:
    model: gidaspw
